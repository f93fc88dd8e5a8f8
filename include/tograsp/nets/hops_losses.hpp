#pragma once
// Training pieces of HOPS: dataset batches as tensors, the paper's losses, checkpoints.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "tograsp/dataset/reader.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/nets/hops.hpp"

namespace tograsp::nets {

inline constexpr int kCheckpointFormat = 2;  // 2: the training camera in the options

struct HopsTargets {
  torch::Tensor p_hand, w_hand, beta, keypoints, p_object, w_object;  // N x 3, N x 3 x 3, ...
  std::vector<std::string> category;
};

// Images as the network input (hand estimates left empty) and the labels as targets.
HopsInput to_input(const dataset::Batch& batch);
HopsTargets to_targets(const dataset::Batch& batch);

// The 21 joint positions (N x 63, camera frame, metres) of hands at (p_H N x 3, W_H N x 3 x 3)
// with joint angles beta (N x 21, clamped to the joint limits): the H-JP hand input.
torch::Tensor hand_keypoints(const hand::HandModel& hand, const torch::Tensor& p_hand,
                             const torch::Tensor& w_hand, const torch::Tensor& beta);

// H-JP inputs for hands whose orientation W_H was perturbed to R W_H (noisy_w_hand): the true
// keypoints turned by R about the hand origin p_H.
torch::Tensor rotate_keypoints(const torch::Tensor& keypoints, const torch::Tensor& p_hand,
                               const torch::Tensor& w_hand, const torch::Tensor& noisy_w_hand);

// Indices of the samples that show an object (hand-only samples, as from FHB, have the
// category "").
std::vector<int64_t> object_samples(const std::vector<std::string>& categories);

struct HopsLosses {
  torch::Tensor total, hand, object, refined;
};

// MSE on positions, rotation matrices and joint angles (paper Sec. IV-A); the object
// orientation loss is the MSE between the R_O representations of the category (Fig. 3) of each
// sample. Samples without an object (category "") count for the initial hand only.
// `symmetry_of` maps a category name to its symmetry; throws InputError for an unknown one.
// `position_weight` scales the position terms (metres; 1 is the paper's plain sum).
HopsLosses hops_losses(const HopsOutput& out, const HopsTargets& target,
                       const std::function<geometry::Symmetry(const std::string&)>& symmetry_of,
                       double position_weight = 1.0);

// Writes <file> (weights) and <file>.json (format, options, categories, epoch), atomically.
void save_checkpoint(const std::filesystem::path& file, HopsNet& net,
                     const std::vector<std::string>& categories, int epoch);
// The network options a checkpoint was made with (from <file>.json). Throws InputError naming
// the file when it is missing or malformed.
HopsOptions checkpoint_options(const std::filesystem::path& file);

// Row i of an N x 3 x 3 tensor (any float type) as a matrix.
Eigen::Matrix3d matrix_at(const torch::Tensor& t, int64_t i);

// A voxel grid as a 1 x V x V x V float tensor (the input of HopsNet::encode_voxels).
torch::Tensor voxel_tensor(const geometry::VoxelGrid& grid);

// Loads weights into `net`; throws InputError naming the file when the format, the options
// (network shape) or the category list differ, or the weights do not fit. Returns the epoch.
int load_checkpoint(const std::filesystem::path& file, HopsNet& net,
                    const std::vector<std::string>& categories);

// Copies into `net` every parameter and buffer of the checkpoints `files` (any options, one
// network for all) whose name and shape match, their mean over the files (integer buffers: the
// first's), and of a linear layer's weights whose inputs differ at their end (the crop boxes,
// the hand input) the columns both have, the others zero; returns how many tensors were copied
// and how many of `net`'s were left as they were. Throws InputError naming the file as
// load_checkpoint does (options and categories aside), for no files, or for files whose
// network options differ.
std::pair<int, int> init_from_checkpoint(const std::vector<std::filesystem::path>& files,
                                         HopsNet& net, const std::vector<std::string>& categories);

}  // namespace tograsp::nets
