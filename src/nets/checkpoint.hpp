#pragma once
// Checkpoint bookkeeping shared by the trainers of the nets module (not installed).
#include <torch/optim/optimizer.h>
#include <torch/serialize.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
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

// Where a trainer starts: the first epoch to run, and the metrics log and curves so far.
struct TrainingStart {
  int epoch = 0;
  bool resumed = false;  // from a checkpoint (whatever its epoch), not a new run
  std::string log;
  std::vector<double> train, val;
};

// Epoch 0 when `ckpt` does not exist; with it and `resume`, the epoch after the one that
// load_weights (which loads the network and checks its options) returns, the optimizer's state
// read from `optimizer_file` and the curves from `log_file`. Throws InputError naming `ckpt`
// when it exists without `resume`.
TrainingStart start_training(const std::filesystem::path& ckpt,
                             const std::filesystem::path& optimizer_file,
                             const std::filesystem::path& log_file, bool resume,
                             torch::optim::Optimizer& optimizer,
                             const std::function<int()>& load_weights);

// "validation loss 0.1234", or "no validation data" for a NaN: every trainer's log line.
std::string validation_text(double val_loss);

// The end of a training epoch of the seg and TOG trainers: the losses appended to the curves
// and the log text; then the weights (torch_bytes), <ckpt>.json = meta, the optimizer's state,
// <out>/metrics.jsonl and <out>/training.png written atomically; a log line.
// A NaN val_loss means no validation data: null in metrics.jsonl, said so in the log.
void end_epoch(const std::filesystem::path& out, const std::filesystem::path& ckpt,
               const std::filesystem::path& optimizer, const nlohmann::json& meta, int epoch,
               double train_loss, double val_loss, std::string& log, std::vector<double>& train,
               std::vector<double>& val, const std::string& weights,
               const std::string& optimizer_state);

// torch::save into memory, for core::write_file_atomic: the archive inside is named "archive",
// not after a file, so that equal weights make equal bytes (a resumed run's checkpoint = an
// uninterrupted run's); and LibTorch's zip writer never meets a full disk, where it throws from
// a destructor and aborts the process.
template <class T>
std::string torch_bytes(const T& value) {
  std::ostringstream out(std::ios::binary);
  torch::save(value, out);
  return out.str();
}

}  // namespace tograsp::nets
