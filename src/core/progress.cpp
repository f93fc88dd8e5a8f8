#include "tograsp/core/progress.hpp"

#include <spdlog/spdlog.h>

namespace tograsp::core {

Progress::Progress(std::string label, std::size_t total, std::chrono::milliseconds every)
    : label_(std::move(label)),
      total_(total),
      every_(every),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  finish();
}

void Progress::tick(std::size_t n) {
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (now - last_print_ < every_) return;
  last_print_ = now;
  print(false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  print(true);
}

void Progress::print(bool final_line) {
  if (!spdlog::should_log(spdlog::level::info)) return;
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::size_t done = done_.load();
  const double rate = secs > 0 ? static_cast<double>(done) / secs : 0.0;
  if (final_line) {
    spdlog::info("{}: {}/{} done in {:.1f} s ({:.1f}/s)", label_, done, total_, secs, rate);
    return;
  }
  const double eta = rate > 0 ? static_cast<double>(total_ - std::min(done, total_)) / rate : 0;
  spdlog::info("{}: {}/{} ({:.1f}/s, ETA {:.0f} s)", label_, done, total_, rate, eta);
}

}  // namespace tograsp::core
