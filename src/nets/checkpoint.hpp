#pragma once
// Checkpoint bookkeeping shared by the trainers of the nets module (not installed).
#include <torch/serialize.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tograsp/core/error.hpp"

namespace tograsp::nets {

// Appended to the messages about a missing or unreadable model: where release models come from.
inline constexpr const char* kModelHint = " (scripts/train-models.sh trains the release models)";

// <file>.json, checked to describe a `network` checkpoint of `format`. Throws InputError naming
// the file when it is missing, malformed or of another kind; `what` names the kind in messages.
nlohmann::json read_checkpoint_meta(const std::filesystem::path& file, const std::string& network,
                                    int format, const std::string& what);

// The per-epoch losses of a metrics.jsonl (train_loss, val_loss), appended to the curves;
// returns the file's text, to which later epochs are appended.
std::string read_metrics_log(const std::filesystem::path& log_file, std::vector<double>& train,
                             std::vector<double>& val);

// "validation loss 0.1234", or "no validation data" for a NaN: every trainer's log line.
std::string validation_text(double val_loss);

// The end of a training epoch of the seg and TOG trainers: the losses appended to the curves
// and the log text; then the weights (save_weights into a temporary path), <ckpt>.json = meta,
// the optimizer, <out>/metrics.jsonl and <out>/training.png written atomically; a log line.
// A NaN val_loss means no validation data: null in metrics.jsonl, said so in the log.
void end_epoch(const std::filesystem::path& out, const std::filesystem::path& ckpt,
               const std::filesystem::path& optimizer, const nlohmann::json& meta, int epoch,
               double train_loss, double val_loss, std::string& log, std::vector<double>& train,
               std::vector<double>& val,
               const std::function<void(const std::filesystem::path&)>& save_weights,
               const std::function<void(const std::filesystem::path&)>& save_optimizer);

// torch::save through a stream: the archive inside is named "archive", not after the temporary
// file, so that equal weights make equal bytes (a resumed run's checkpoint = an uninterrupted
// run's). Throws IoError when the file cannot be written.
template <class T>
void save_torch(const T& value, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  torch::save(value, out);
  out.close();
  if (!out) throw core::IoError(file.string() + ": cannot write");
}

}  // namespace tograsp::nets
