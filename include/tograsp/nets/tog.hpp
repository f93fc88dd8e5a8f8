#pragma once
// TOG-T (task suitability) and TOG-S (stability) networks (paper Sec. III-B, IV-B): two 3-D
// convolutions on the 50^3 grid, flattened, concatenated with g (and, for TOG-T, the task as a
// one-hot), a hidden layer of 256 and one logit. The first fully connected layer splits into
// a grid term and a grasp term, so the grid term is computed once per object and any number of
// grasps are scored by the grasp-dependent layers only (TogModel::encode / score). A TOG-S
// may also read the grid where each grasp is (TogTrainOptions::local_crop): a third term of the
// hidden layer, from the grid sampled between the gripper's fingers. No LibTorch in this header.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/nets/distributed.hpp"

namespace tograsp::nets {

inline constexpr int kGraspFeatures = 11;
using GraspFeatures = std::array<float, kGraspFeatures>;

// g as the networks see it, relative to the object's grid: the contact in grid coordinates
// scaled to [-1, 1], the normal, cos and sin of the roll, the offset in grid units (2 / grid
// side) and in decimetres, and the grid's side in decimetres. The grid is scaled to fit the
// object, so the side is the only metric size the networks see (a 5 cm and a 12 cm bottle
// share one grid, not one gripper opening).
GraspFeatures grasp_features(const grasp::SurfaceGrasp& g, const geometry::GridFrame& frame);

enum class TogKind { kTask, kStability };

struct TogSample {
  int object = 0;  // index into TogData::grids
  GraspFeatures g{};
  int task = -1;  // index into the task list (TOG-T), -1 for TOG-S
  float label = 0;
};

struct TogData {
  std::vector<geometry::VoxelGrid> grids;
  std::vector<std::string> objects;     // "category/id" of each grid
  std::vector<std::string> categories;  // of each grid
  std::vector<TogSample> samples;
};

struct TogTrainOptions {
  std::filesystem::path out;
  int epochs = 10, batch_size = 256;
  // Samples of one object that share a grid encoding in a batch: the 3-D convolutions run once
  // per object and step (one dropout draw), the grasp layers once per sample.
  int grasps_per_object = 32;
  double learning_rate = 1e-3;
  double voxel_dropout = 0.5;  // occupied voxels removed per training sample (partial views)
  bool balance = true;         // weight positives by negatives / positives (at most 20) in the loss
  bool size_input = true;      // false: the grid's side is zeroed in g (the size ablation)
  nlohmann::json gripper;      // TOG-S: the labels' gripper (grasp::Gripper::to_json), recorded
  // TOG-S: also read the grid where the grasp is, sampled at points fixed in this gripper's
  // frame over its closing region (docs/tog.md, "The local view"). Throws InputError for TOG-T.
  std::optional<grasp::Gripper> local_crop;
  bool resume = false;
  std::uint64_t seed = 1;
  // Several processes: each takes its share of every batch; rank 0 writes the checkpoint. The
  // result equals one process's up to float rounding when voxel_dropout is 0 (each rank draws
  // its own dropout masks otherwise).
  DistOptions dist;
};

struct TogTrainSummary {
  int epochs_run = 0;
  double last_train_loss = 0, last_val_loss = 0, samples_per_second = 0;
};

// `tasks`: the one-hot's tasks for TOG-T, empty for TOG-S. Writes <out>/tog.pt (+ .json with
// kind, tasks and the task list of each category, optimizer, metrics.jsonl, training.png).
// Throws InputError for empty data, a grid that is not 50^3, or an existing checkpoint without
// --resume (or one of another kind or task set with it).
TogTrainSummary train_tog(
    TogKind kind, const TogData& train, const TogData* val, const std::vector<std::string>& tasks,
    const std::vector<std::pair<std::string, std::vector<std::string>>>& category_tasks,
    const TogTrainOptions& options);

class TogModel {
 public:
  // Loads <dir>/tog.pt. Throws InputError for a missing or foreign checkpoint.
  explicit TogModel(const std::filesystem::path& dir);
  ~TogModel();
  TogModel(const TogModel&) = delete;
  TogModel& operator=(const TogModel&) = delete;

  TogKind kind() const;
  const std::vector<std::string>& tasks() const;
  // TOG-S: the gripper its labels were made with (grasp::Gripper::to_json); null for TOG-T and
  // for checkpoints made before grippers were recorded (the builtin Franka Hand's).
  const nlohmann::json& gripper() const;
  // The weight its positives had in the training loss (1: none, or a checkpoint made before
  // it was recorded). Such a network's odds are that many times the labels' odds.
  double positive_weight() const;
  // The index of `task` in tasks() for an object of `category`; throws InputError naming both
  // when the category has no such task or the model was trained for another category set.
  int task_index(const std::string& category, const std::string& task) const;

  struct Features {
    std::vector<float> values;  // the grid's term of the first layer
    std::vector<float> grid;    // the occupancy, for a TOG-S with a local view; else empty
  };
  // Throws InputError for a grid of another size.
  Features encode(const geometry::VoxelGrid& grid) const;
  // Probabilities (sigmoid of the logit), one per grasp, in batched passes of the
  // grasp-dependent layers. `task`: task_index(...) for TOG-T, -1 for TOG-S.
  std::vector<float> score(const Features& features, const std::vector<GraspFeatures>& grasps,
                           int task) const;
  // The same through the whole network at once (no cache): for tests and evaluation.
  std::vector<float> forward(const geometry::VoxelGrid& grid,
                             const std::vector<GraspFeatures>& grasps, int task) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A probability of a network trained with positives weighted by `positive_weight` (>= 1) turned
// back into one of the labels' balance: its odds divided by the weight.
float prior_corrected(float p, double positive_weight);
// The positive weight of the TOG-S in `dir` from its checkpoint's description alone (1 for one
// made before it was recorded). Throws InputError as TogModel for a missing or foreign model.
double tog_positive_weight(const std::filesystem::path& dir);

struct TogMetrics {
  int samples = 0, positives = 0;
  double accuracy = 0, average_precision = 0, auc = 0;  // at threshold 0.5
  // Per grid and task (an object, or one view of `stability views`): how many there are, how
  // many have a positive, and in how many the best-scored sample is one (what a robot picking
  // the top grasp of a view gets).
  int groups = 0, groups_with_positive = 0, top_positive = 0;
  // Calibration: kReliabilityBins bins of the probability made one of the labels' balance
  // (prior_corrected), each with its count and the means of that probability and of the label
  // (a held share for robust labels); and the mean label of the samples at or above the
  // robot side's threshold, 0.5 on the output as it is (its precision).
  struct Bin {
    int n = 0;
    double predicted = 0, observed = 0;
  };
  std::vector<Bin> reliability;
  int above_threshold = 0;
  double precision = 0;
};
inline constexpr int kReliabilityBins = 10;
TogMetrics evaluate_tog(const TogModel& model, const TogData& data);

// The local view of a TOG-S trained with local_crop, exposed for its test: `grid` sampled
// trilinearly (0 outside) at fixed points of `gripper`'s frame (metres: x closing, y along the
// pads, z approach; x fastest) spanning its open fingers, placed at the pose g encodes.
struct LocalView {
  std::vector<Eigen::Vector3d> points;  // gripper frame
  std::vector<float> values;            // occupancy in [0, 1], one per point
};
LocalView local_view(const geometry::VoxelGrid& grid, const GraspFeatures& g,
                     const grasp::Gripper& gripper);

// The voxel dropout of training, exposed for its test: each occupied voxel of `occupancy`
// (0/1 floats) kept with probability 1 - rate, empty voxels untouched.
std::vector<float> drop_voxels(const std::vector<float>& occupancy, double rate,
                               std::uint64_t seed);

}  // namespace tograsp::nets
