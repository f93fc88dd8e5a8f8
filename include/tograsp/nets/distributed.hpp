#pragma once
// Data-parallel training across processes with c10d (Debian's LibTorch: ProcessGroupGloo over a
// TCPStore): each rank takes its share of every global batch, gradients are summed across
// ranks each step, and rank 0 alone writes checkpoints and logs. No LibTorch in this header.
#include <string>

namespace tograsp::nets {

struct DistOptions {
  int world = 1, rank = 0;
  std::string store = "127.0.0.1:29500";  // host:port of rank 0's TCPStore
  bool enabled() const { return world > 1; }
  // WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT when WORLD_SIZE is set, else one process.
  // Throws InputError naming the variable for a malformed value.
  static DistOptions from_env();
  // Throws InputError unless 0 <= rank < world and store is host:port.
  void check() const;
};

}  // namespace tograsp::nets
