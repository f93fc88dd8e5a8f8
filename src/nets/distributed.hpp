#pragma once
// Internal: the process group behind DistOptions (LibTorch inside).
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "tograsp/nets/distributed.hpp"

namespace tograsp::nets {

// Held while LibTorch's global generator is seeded and a network's weights are drawn, so that
// ranks run as threads of one process (the tests) draw the weights one process would.
std::mutex& init_mutex();

// A network (a LibTorch module holder) with its weights drawn from `seed`, under init_mutex().
template <class Net, class... Args>
Net seeded(std::uint64_t seed, Args&&... args) {
  const std::lock_guard<std::mutex> hold(init_mutex());
  torch::manual_seed(seed);
  return Net(std::forward<Args>(args)...);
}

// LibTorch's global generator (dropout layers, voxel dropout) seeded from the run's seed, the
// stage, the epoch and the rank: a run resumed at an epoch draws what the uninterrupted run drew.
void seed_epoch(std::uint64_t seed, const std::string& stage, int epoch, int rank);

class ProcessGroup {
 public:
  // Connects to (rank 0: starts) the TCPStore and joins the Gloo group; blocks until every rank
  // has joined. Throws IoError when the store cannot be reached.
  explicit ProcessGroup(const DistOptions& options);
  ~ProcessGroup();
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
};

// The data-parallel side of a training loop; with one process, plain optimiser steps.
class DataParallel {
 public:
  // Joins the group when options.world > 1 (throws IoError if it cannot) and gives every rank
  // rank 0's values of `parameters`.
  DataParallel(const DistOptions& options, std::vector<torch::Tensor> parameters,
               torch::optim::Optimizer& optimizer);
  bool lead() const { return options_.rank == 0; }  // rank 0 validates and writes
  // The optimiser step on the gradients summed over ranks (after the caller's backward passes).
  void step();
  // One step on a global batch of n samples: each of this rank's shares [lo, hi) contributes
  // loss_of(lo, hi) (the mean over those samples) weighted by (hi - lo) / n. Returns the batch's
  // loss, summed over ranks.
  double batch_step(std::size_t n,
                    const std::function<torch::Tensor(std::size_t, std::size_t)>& loss_of);
  // `value` summed over ranks.
  double sum(double value);

 private:
  DistOptions options_;
  std::vector<torch::Tensor> parameters_;
  torch::optim::Optimizer& optimizer_;
  std::unique_ptr<ProcessGroup> group_;
};

}  // namespace tograsp::nets
