#pragma once
// Progress of a long loop on stderr: "label: done/total (rate/s, ETA)". Thread-safe; prints
// at most every `every` (half a second by default) and once at the end, and stays silent below
// log level info.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace tograsp::core {

class Progress {
 public:
  Progress(std::string label, std::size_t total,
           std::chrono::milliseconds every = std::chrono::milliseconds(500));
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void tick(std::size_t n = 1);
  // Prints the final line; called by the destructor if not called before.
  void finish();
  std::size_t done() const { return done_.load(); }

 private:
  void print(bool final_line);

  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::chrono::milliseconds every_;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::mutex mutex_;
  bool finished_ = false;
};

// Seconds per stage of a pipeline: each lap() appends (stage, time since the last lap, or since
// construction) to `out`.
class LapTimer {
 public:
  explicit LapTimer(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    out_.emplace_back(stage, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace tograsp::core
