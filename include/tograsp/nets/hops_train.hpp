#pragma once
// Training HOPS on a synthetic dataset (tograsp hops train): Adam, the paper's losses, the
// Siamese shape embedding against the library's voxel grids, validation losses every epoch,
// atomic checkpoints with --resume, a training-curve PNG and a metrics log.
#include <filesystem>
#include <string>

#include <cstdint>

#include "tograsp/nets/distributed.hpp"
#include "tograsp/nets/hops_options.hpp"

namespace tograsp::nets {

struct HopsTrainOptions {
  std::filesystem::path data, out;
  int epochs = 10, batch_size = 32;
  double learning_rate = 1e-3;
  double position_weight = 1;  // on the position MSE terms (metres); 1: the paper's plain sum
  // Cosine decay of the rate over the epochs (set at each epoch's start), so that the last
  // epochs average out the step-to-step noise of a constant rate; false: a constant rate.
  bool cosine_rate = true;
  // Unaugmented training batches whose mean batch-norm statistics replace the running ones
  // after each epoch, before validation and the checkpoint (0: keep the running averages).
  int batch_norm_batches = 200;
  double hand_noise_deg = 30;  // noise on each Euler angle of W_H fed to o_W (paper Sec. IV-A)
  bool augment = true;
  bool resume = false;
  // Model directories whose weights start a new run (not a resumed one) wherever a parameter or
  // buffer has the same name and shape, their mean when several (init_from_checkpoint); the
  // others keep their seeded values. Empty: none. With epochs = 0 the run only settles the
  // batch-norm statistics and writes the checkpoint.
  std::vector<std::filesystem::path> init;
  std::uint64_t seed = 1;
  HopsOptions network;
  DistOptions dist;  // ranks and shares of each batch (nets/distributed.hpp)
};

struct HopsTrainSummary {
  int epochs_run = 0;
  double last_train_loss = 0, last_val_loss = 0;
  double samples_per_second = 0;
};

// Throws InputError for a missing or foreign dataset, a library the dataset names that is
// gone, a checkpoint that does not match (with --resume) or an --init model that cannot be
// read; IoError when a rank cannot join.
// With several shares the Siamese loss pairs images within a share only.
HopsTrainSummary train_hops(const HopsTrainOptions& options);

}  // namespace tograsp::nets
