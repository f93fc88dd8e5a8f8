#pragma once
// Internal: the process group behind DistOptions (LibTorch inside).
#include <torch/torch.h>

#include <memory>
#include <mutex>

#include "tograsp/nets/distributed.hpp"

namespace tograsp::nets {

// Held while LibTorch's global generator is seeded and a network's weights are drawn, so that
// ranks run as threads of one process (the tests) draw the weights one process would.
std::mutex& init_mutex();

class ProcessGroup {
 public:
  // Connects to (rank 0: starts) the TCPStore and joins the Gloo group; blocks until every rank
  // has joined. Throws IoError when the store cannot be reached.
  explicit ProcessGroup(const DistOptions& options);
  ~ProcessGroup();
  int rank() const { return rank_; }
  int world() const { return world_; }
  // Rank 0's values of every tensor, copied into the others' (the starting weights).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  // Sums each parameter's gradient across ranks, in place; a gradient undefined on every rank
  // stays undefined.
  void sum_gradients(const std::vector<torch::Tensor>& parameters);
  // The sum of a scalar across ranks.
  double sum(double value);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, world_ = 1;
};

}  // namespace tograsp::nets
