#include "checkpoint.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"

namespace tograsp::nets {

nlohmann::json read_checkpoint_meta(const std::filesystem::path& file, const std::string& network,
                                    int format, const std::string& what) {
  const std::filesystem::path meta_file = file.string() + ".json";
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::read_file(meta_file));
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(meta_file.string(), "",
                           "a " + what + " checkpoint description (" + e.what() + ")" + kModelHint);
  }
  if (meta.value("format", -1) != format || meta.value("network", "") != network) {
    throw core::InputError(
        meta_file.string(), "format",
        "a " + what + " checkpoint of format " + std::to_string(format) + kModelHint);
  }
  return meta;
}

std::string read_metrics_log(const std::filesystem::path& log_file, std::vector<double>& train,
                             std::vector<double>& val) {
  std::string log = core::read_file(log_file);
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    try {
      const auto j = nlohmann::json::parse(line);
      train.push_back(j.at("train_loss").get<double>());
      const auto& v = j.at("val_loss");  // null: no validation data
      val.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    } catch (const nlohmann::json::exception&) {
      throw core::InputError(log_file.string(), "", "one JSON line of losses per epoch");
    }
  }
  return log;
}

TrainingStart start_training(const std::filesystem::path& ckpt,
                             const std::filesystem::path& optimizer_file,
                             const std::filesystem::path& log_file, bool resume,
                             torch::optim::Optimizer& optimizer,
                             const std::function<int()>& load_weights) {
  TrainingStart start;
  if (!std::filesystem::exists(ckpt)) return start;
  if (!resume)
    throw core::InputError(ckpt.string(), "", "no earlier checkpoint (use --resume to continue)");
  start.epoch = load_weights() + 1;
  start.resumed = true;
  torch::load(optimizer, optimizer_file.string());
  start.log = read_metrics_log(log_file, start.train, start.val);
  spdlog::info("resuming after epoch {}", start.epoch - 1);
  return start;
}

std::string validation_text(double val_loss) {
  return std::isfinite(val_loss) ? fmt::format("validation loss {:.4f}", val_loss)
                                 : "no validation data";
}

void end_epoch(const std::filesystem::path& out, const std::filesystem::path& ckpt,
               const std::filesystem::path& optimizer, const nlohmann::json& meta, int epoch,
               double train_loss, double val_loss, std::string& log, std::vector<double>& train,
               std::vector<double>& val, const std::string& weights,
               const std::string& optimizer_state) {
  train.push_back(train_loss);
  val.push_back(val_loss);
  const bool validated = std::isfinite(val_loss);
  log += nlohmann::json{{"epoch", epoch},
                        {"train_loss", train_loss},
                        {"val_loss", validated ? nlohmann::json(val_loss) : nlohmann::json()}}
             .dump() +
         "\n";
  core::write_file_atomic(ckpt, weights);
  core::write_file_atomic(std::filesystem::path(ckpt.string() + ".json"), meta.dump(1) + "\n");
  core::write_file_atomic(optimizer, optimizer_state);
  core::write_file_atomic(out / "metrics.jsonl", log);
  core::write_curves_png(out / "training.png", train, val);
  spdlog::info("epoch {}: train loss {:.4f}, {}", epoch, train_loss, validation_text(val_loss));
}

}  // namespace tograsp::nets
