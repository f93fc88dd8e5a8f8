#pragma once
// Data-parallel training across processes with c10d (Debian's LibTorch: ProcessGroupGloo over a
// TCPStore): each global batch is cut into world x accumulate shares, rank r computes shares
// r accumulate ... (r + 1) accumulate - 1, gradients are summed across shares and ranks before
// each step, and rank 0 alone validates and writes checkpoints and logs. The result equals one
// process with accumulate = world x accumulate, up to float rounding (docs/scale.md). No
// LibTorch in this header.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace tograsp::nets {

struct DistOptions {
  int world = 1, rank = 0;
  std::string store = "127.0.0.1:29500";  // host:port of rank 0's TCPStore
  int accumulate = 1;                     // shares per rank and global batch
  bool enabled() const { return world > 1; }
  // Of a global batch of n samples, the sample ranges [lo, hi) of this rank's shares (some
  // empty when n < world x accumulate).
  std::vector<std::pair<std::size_t, std::size_t>> shares(std::size_t n) const;
  // WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT when WORLD_SIZE is set, else one process.
  // Throws InputError naming the variable for a malformed value.
  static DistOptions from_env();
  // Throws InputError unless 0 <= rank < world, accumulate >= 1 and store is host:port.
  void check() const;
};

}  // namespace tograsp::nets
