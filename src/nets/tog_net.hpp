#pragma once
// The TOG network (paper Fig. 4) and what its trainer and its model share (private to nets/).
#include <torch/torch.h>

#include "tograsp/nets/tog.hpp"

namespace tograsp::nets {

// Format 2: g carries the grid's side (kGraspFeatures 11).
inline constexpr int kTogFormat = 2, kGrid = 50;

// 50^3 -> conv 5 stride 2 -> 25^3 x 16 -> conv 3 stride 2 -> 13^3 x 32 -> max-pool 2 -> 6^3 x 32.
inline constexpr int kFlat = 32 * 6 * 6 * 6;

// The local view of TOG-S (`--local-crop`): the grid sampled at points fixed in the gripper
// frame, spanning the closing stroke and the fingers' length, so that what lies between the
// fingers is read where the grasp is, not inferred from a global code plus a position.
inline constexpr int kCropX = 16, kCropY = 4, kCropZ = 8, kCropHidden = 128;

// kCropX * kCropY * kCropZ points (metres, gripper frame: x closing, y along the pads, z
// approach), x fastest: from the outer faces of the open fingers, a finger width either side
// of the pads, from behind the palm's face to past the fingertips.
torch::Tensor crop_points(const grasp::Gripper& g);

// The local view of each grasp (M x K occupancies in [0, 1]): grid row[i] of `grids`
// (B x 1 x 50^3, contiguous) sampled trilinearly, 0 outside, at `crop_at` (crop_points) placed
// by g's gripper pose (grasp::gripper_pose). A plain loop: the values are inputs, not
// differentiated, and LibTorch's grid_sample spent most of its time allocating M x K x 3
// coordinates (4 000 grasps/s scored against 127 000 here, bench_tog). g is read back as
// grasp_features wrote it.
torch::Tensor sample_crop(const torch::Tensor& grids, const torch::Tensor& row,
                          const torch::Tensor& g, const torch::Tensor& crop_at);

// A 50^3 grid as a 1 x 50 x 50 x 50 tensor. Throws InputError for another size.
torch::Tensor grid_tensor(const geometry::VoxelGrid& g);
// `x` with each element zeroed with probability `rate` (voxel dropout), unscaled.
torch::Tensor drop(const torch::Tensor& x, double rate);
// The checkpoint's "network": "tog-t" or "tog-s".
const char* kind_name(TogKind k);

struct TogNetImpl : torch::nn::Module {
  // `crop`: crop_points of the gripper, or undefined for no local view.
  TogNetImpl(int tasks, bool size_input = true, torch::Tensor crop = {}) : tasks(tasks) {
    // Multiplies g: all ones, or the grid's side zeroed (the size ablation). A buffer, so that
    // the checkpoint carries it.
    auto mask = torch::ones({1, kGraspFeatures});
    if (!size_input) mask[0][kGraspFeatures - 1] = 0;
    feature_mask = register_buffer("feature_mask", mask);
    conv1 = register_module(
        "conv1", torch::nn::Conv3d(torch::nn::Conv3dOptions(1, 16, 5).stride(2).padding(2)));
    conv2 = register_module(
        "conv2", torch::nn::Conv3d(torch::nn::Conv3dOptions(16, 32, 3).stride(2).padding(1)));
    grid_fc = register_module("grid_fc", torch::nn::Linear(kFlat, 256));
    grasp_fc = register_module(
        "grasp_fc",
        torch::nn::Linear(torch::nn::LinearOptions(kGraspFeatures + tasks, 256).bias(false)));
    if (crop.defined()) {
      crop_at = register_buffer("crop_points", crop);
      crop_fc1 = register_module("crop_fc1", torch::nn::Linear(crop.size(0), kCropHidden));
      crop_fc2 = register_module(
          "crop_fc2", torch::nn::Linear(torch::nn::LinearOptions(kCropHidden, 256).bias(false)));
    }
    out = register_module("out", torch::nn::Linear(256, 1));
  }
  // N x 1 x 50^3 -> N x 256: the grid's term of the first fully connected layer.
  torch::Tensor encode(const torch::Tensor& grid) {
    auto x = torch::relu(conv1->forward(grid));
    x = torch::max_pool3d(torch::relu(conv2->forward(x)), 2);
    return grid_fc->forward(x.flatten(1));
  }
  // Logits of grasps (M x kGraspFeatures, tasks one-hot appended inside) on encoded grids
  // (M x 256, one row per grasp); the local view reads grid row[i] of `grids`.
  torch::Tensor head(const torch::Tensor& encoded, const torch::Tensor& g,
                     const torch::Tensor& task, const torch::Tensor& grids,
                     const torch::Tensor& row) {
    auto in = g * feature_mask;
    if (tasks > 0) in = torch::cat({in, torch::one_hot(task, tasks).to(torch::kFloat32)}, 1);
    auto hidden = encoded + grasp_fc->forward(in);
    if (crop_fc1)
      hidden = hidden + crop_fc2->forward(
                            torch::relu(crop_fc1->forward(sample_crop(grids, row, g, crop_at))));
    return out->forward(torch::relu(hidden)).squeeze(1);
  }
  int tasks;
  torch::Tensor feature_mask, crop_at;
  torch::nn::Conv3d conv1{nullptr}, conv2{nullptr};
  torch::nn::Linear grid_fc{nullptr}, grasp_fc{nullptr}, crop_fc1{nullptr}, crop_fc2{nullptr},
      out{nullptr};
};
TORCH_MODULE(TogNet);

}  // namespace tograsp::nets
