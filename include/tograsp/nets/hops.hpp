#pragma once
// The HOPS network (paper Sec. III-A, IV-A): hand and object pose and shape from one RGB image.
//   hand:    h_p: X -> p_H;  h_Wb: X_H^c -> (W_H, beta)
//   object:  o_p: (X_O, p_H) -> p_O;  o_W: (X_O^c, W_H) -> W_O;  o_M: X_O^c -> delta(X_O^c)
//   shape:   delta(M_V): 50^3 voxels -> embedding; P(match) = sigmoid(a cos(dx, dm) + b)
//   refine:  h'_p: (X features, p_O) -> p_H';  h'_Wb: (X_H^c features, W_O) -> (W_H', beta')
// Rotations are predicted as 6 numbers mapped to SO(3) by Gram-Schmidt (Zhou et al. 2019).
// This header is for the nets module and its users; it pulls in LibTorch.
#include <torch/torch.h>

#include <functional>

#include "tograsp/nets/hops_options.hpp"

namespace tograsp::nets {

// N x 6 -> N x 3 x 3 rotations: the first two columns by Gram-Schmidt, the third their cross.
torch::Tensor rotation_from_6d(const torch::Tensor& x);

// The category representation R_O of paper Fig. 3 for a batch of rotations (N x 3 x 3):
// axial about `axis` -> N x 3; reflection across the plane normal to `axis` -> N x 15
// (the two kept columns, then u u^T row-major). Matches geometry::orientation_representation.
torch::Tensor orientation_representation(const torch::Tensor& w, bool axial, int axis);

// Image positions (N x 3: u and v, the ray's slopes over tan_half, and d) to camera-frame points
// (metres): z = depth * exp(d) (d clamped to [-3, 3]), x = u tan_half z, y = v tan_half z.
// `depth`: N x 1 or 1 x 1 metres; tan_half: tan of half the horizontal field of view.
torch::Tensor back_project(const torch::Tensor& y, const torch::Tensor& depth, double tan_half);
torch::Tensor back_project(const torch::Tensor& y, double depth, double tan_half);

struct HopsOutput {
  torch::Tensor p_hand, w_hand, beta;  // initial hand: N x 3, N x 3 x 3, N x 21
  torch::Tensor p_object, w_object;    // N x 3, N x 3 x 3
  torch::Tensor shape;                 // delta(X_O^c), N x E, unit length
  torch::Tensor p_hand_refined, w_hand_refined,
      beta_refined;  // equal to the initial ones without refinement
};

struct HopsInput {
  torch::Tensor x, hand_crop, object_only, object_crop;  // N x 3 x S x S, in [-1, 1]
  // Hand estimates fed to the object predictor. Empty: the network's own (inference order of
  // the paper); during training the ground truth, with noise on W_H.
  torch::Tensor p_hand, w_hand, keypoints;  // N x 3, N x 3 x 3, N x 63 (camera frame, for H-JP)
  // H-JP without given keypoints: the joint positions (N x 63, camera frame, metres) of the
  // network's own initial hand (p_H, W_H, beta).
  std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&)>
      keypoints_of;
  torch::Tensor crop_boxes;  // N x 6 (dataset::Batch::crop_boxes); needed with options.crop_boxes
};

class HopsNetImpl : public torch::nn::Module {
 public:
  explicit HopsNetImpl(const HopsOptions& options = {});
  // Hand without the object, then the object with the hand, then the refined hand.
  HopsOutput forward(const HopsInput& in);
  // delta(M_V) for N x 1 x V x V x V occupancy grids: N x E, unit length.
  torch::Tensor encode_voxels(const torch::Tensor& voxels);
  // Match logits between image embeddings (N x E) and voxel embeddings (M x E): N x M.
  torch::Tensor match_logits(const torch::Tensor& image_embedding,
                             const torch::Tensor& voxel_embedding);
  const HopsOptions& options() const { return options_; }

 private:
  HopsOptions options_;
  torch::nn::Sequential x_trunk{nullptr}, hand_crop_trunk{nullptr}, object_trunk{nullptr},
      object_crop_trunk{nullptr};
  torch::nn::Sequential voxel_trunk{nullptr};
  torch::nn::Sequential h_p{nullptr}, h_wb{nullptr}, o_p{nullptr}, o_w{nullptr}, o_m{nullptr},
      voxel_head{nullptr};
  torch::nn::Sequential h_p_refine{nullptr}, h_wb_refine{nullptr};
  torch::nn::Sequential x_feature{nullptr}, hand_crop_feature{nullptr};
  torch::Tensor match_scale, match_bias;
};
TORCH_MODULE(HopsNet);

}  // namespace tograsp::nets
