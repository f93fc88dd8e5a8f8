#pragma once
// One seeded source for every random choice. Streams are derived from (seed, key) so that an
// item's randomness depends on its stable id only: shards and resumed runs reproduce it.
// The generator and the distributions are our own so that results are identical across
// standard libraries.
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

namespace tograsp::core {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  // An independent stream for `key` (e.g. "knife/17"); same seed and key, same stream.
  Rng derive(std::string_view key) const;

  std::uint64_t next_u64();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  int uniform_int(int lo, int hi);       // [lo, hi], inclusive; std::invalid_argument if hi < lo
  double normal(double mean = 0.0, double stddev = 1.0);
  bool bernoulli(double p);
  // Fisher-Yates: a uniformly random order of `items`, the same for the same stream state.
  template <class T>
  void shuffle(std::vector<T>& items) {
    for (std::size_t i = items.size(); i-- > 1;)
      std::swap(items[i], items[static_cast<std::size_t>(uniform_int(0, static_cast<int>(i)))]);
  }

 private:
  std::uint64_t seed_;
  std::uint64_t state_[4];
};

// Stable 64-bit hash (FNV-1a) of a string, for ids, splits and stream derivation.
std::uint64_t stable_hash(std::string_view text);

}  // namespace tograsp::core
