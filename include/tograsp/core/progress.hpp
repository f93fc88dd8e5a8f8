#pragma once
// Progress of a long loop on stderr: "label: done/total (rate/s, ETA)". Thread-safe; prints
// at most every half second and once at the end, and stays silent below log level info.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace tograsp::core {

class Progress {
 public:
  Progress(std::string label, std::size_t total);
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
  std::chrono::steady_clock::time_point start_, last_print_;
  std::mutex mutex_;
  bool finished_ = false;
};

}  // namespace tograsp::core
