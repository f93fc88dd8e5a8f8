#include "tograsp/nets/hops.hpp"

namespace tograsp::nets {

namespace nn = torch::nn;

torch::Tensor rotation_from_6d(const torch::Tensor& x) {
  const auto a = x.slice(1, 0, 3), b = x.slice(1, 3, 6);
  const auto c0 =
      torch::nn::functional::normalize(a, torch::nn::functional::NormalizeFuncOptions().dim(1));
  const auto b_proj = b - (c0 * b).sum(1, true) * c0;
  const auto c1 = torch::nn::functional::normalize(
      b_proj, torch::nn::functional::NormalizeFuncOptions().dim(1));
  const auto c2 = torch::cross(c0, c1, 1);
  return torch::stack({c0, c1, c2}, 2);  // columns
}

torch::Tensor orientation_representation(const torch::Tensor& w, bool axial, int axis) {
  if (axial) return w.select(2, axis);
  const int i = std::min((axis + 1) % 3, (axis + 2) % 3),
            j = std::max((axis + 1) % 3, (axis + 2) % 3);
  const auto u = w.select(2, axis);
  const auto outer = torch::bmm(u.unsqueeze(2), u.unsqueeze(1)).reshape({w.size(0), 9});
  return torch::cat({w.select(2, i), w.select(2, j), outer}, 1);
}

namespace {

// Strided 3x3 convolutions halving the size each time down to 4 x 4, then flattened.
nn::Sequential conv_trunk(int size, int channels = 16) {
  nn::Sequential s;
  int in = 3, out = channels;
  for (int side = size; side > 4; side /= 2, in = out, out = std::min(out * 2, 128)) {
    s->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(2).padding(1)));
    s->push_back(nn::BatchNorm2d(out));
    s->push_back(nn::ReLU());
  }
  s->push_back(nn::Flatten());
  return s;
}

int trunk_features(int size, int channels = 16) {
  int out = channels, last = 3;
  for (int side = size; side > 4; side /= 2) last = out, out = std::min(out * 2, 128);
  return last * 16;
}

nn::Sequential mlp(int in, int hidden, int out) {
  return nn::Sequential(nn::Linear(in, hidden), nn::ReLU(), nn::Linear(hidden, out));
}

// o_p is given W_H: H-PC with position_hand_rotation (H-JP's joints already carry it).
bool position_reads_hand_rotation(const HopsOptions& o) {
  return o.object_uses_hand && !o.hand_as_joints && o.position_hand_rotation;
}

constexpr double kDecimetre = 10;   // metres -> decimetres: hand positions and offsets near 1
constexpr double kMeanDepth = 0.5;  // metres: the depth an image-position output of 0 stands for

}  // namespace

torch::Tensor back_project(const torch::Tensor& y, const torch::Tensor& depth, double tan_half) {
  const auto z = depth * torch::exp(y.slice(1, 2, 3).clamp(-3, 3));
  return torch::cat({y.slice(1, 0, 1) * tan_half * z, y.slice(1, 1, 2) * tan_half * z, z}, 1);
}

torch::Tensor back_project(const torch::Tensor& y, double depth, double tan_half) {
  return back_project(y, torch::full({1, 1}, depth, y.options()), tan_half);
}

namespace {

torch::Tensor flat(const torch::Tensor& w) {
  return w.reshape({w.size(0), 9});
}

}  // namespace

HopsNetImpl::HopsNetImpl(const HopsOptions& o) : options_(o) {
  const int fx = trunk_features(o.image_size), fc = trunk_features(o.crop_size);
  const int hidden = 256;
  x_trunk = register_module("x_trunk", conv_trunk(o.image_size));
  hand_crop_trunk = register_module("hand_crop_trunk", conv_trunk(o.crop_size));
  object_trunk = register_module("object_trunk", conv_trunk(o.image_size));
  object_crop_trunk = register_module("object_crop_trunk", conv_trunk(o.crop_size));
  x_feature = register_module("x_feature", nn::Sequential(nn::Linear(fx, hidden), nn::ReLU()));
  hand_crop_feature =
      register_module("hand_crop_feature", nn::Sequential(nn::Linear(fc, hidden), nn::ReLU()));
  const int boxes = o.crop_boxes ? 6 : 0, hand_crop = o.hand_position_crop ? hidden : 0;
  h_p = register_module("h_p", nn::Sequential(nn::Linear(hidden + boxes + hand_crop, 3)));
  h_wb = register_module("h_wb", nn::Sequential(nn::Linear(hidden, 6 + 21)));
  const int hand_dims_p = o.hand_as_joints ? 63 : 3, hand_dims_w = o.hand_as_joints ? 63 : 9;
  const bool rotation = position_reads_hand_rotation(o);
  o_p = register_module(
      "o_p",
      mlp(fx + (o.object_uses_hand ? hand_dims_p : 0) + (rotation ? 9 : 0) + boxes, hidden, 3));
  o_w = register_module("o_w", mlp(fc + (o.object_uses_hand ? hand_dims_w : 0), hidden, 6));
  o_m = register_module("o_m", mlp(fc, hidden, o.embedding));
  h_p_refine = register_module("h_p_refine", mlp(hidden + 3 + boxes + hand_crop, hidden, 3));
  h_wb_refine = register_module("h_wb_refine", mlp(hidden + 9, hidden, 6 + 21));
  nn::Sequential v;
  int in = 1, out = 8;
  for (int side = o.voxel_size; side > 6; side /= 2, in = out, out *= 2) {
    v->push_back(nn::Conv3d(nn::Conv3dOptions(in, out, 3).stride(2).padding(1)));
    v->push_back(nn::BatchNorm3d(out));
    v->push_back(nn::ReLU());
  }
  v->push_back(nn::AdaptiveAvgPool3d(nn::AdaptiveAvgPool3dOptions(2)));
  v->push_back(nn::Flatten());
  voxel_trunk = register_module("voxel_trunk", v);
  voxel_head = register_module("voxel_head", mlp(in * 8, hidden, o.embedding));
  match_scale = register_parameter("match_scale", torch::full({1}, 5.0));
  match_bias = register_parameter("match_bias", torch::full({1}, -2.0));
}

HopsOutput HopsNetImpl::forward(const HopsInput& in) {
  namespace F = torch::nn::functional;
  HopsOutput out;
  const auto fx = x_feature->forward(x_trunk->forward(in.x));
  const auto fh = hand_crop_feature->forward(hand_crop_trunk->forward(in.hand_crop));
  const bool image = options_.image_positions;
  const double tan_half = std::tan(options_.fov_deg * M_PI / 360);
  if (options_.crop_boxes && (!in.crop_boxes.defined() || in.crop_boxes.dim() != 2 ||
                              in.crop_boxes.size(1) != 6 || in.crop_boxes.size(0) != in.x.size(0)))
    throw std::invalid_argument("HOPS with crop boxes: crop_boxes of N x 6 required");
  // The position heads' inputs: image features, then the crops' boxes when the model has them.
  const auto with_boxes = [&](std::vector<torch::Tensor> parts) {
    if (options_.crop_boxes) parts.push_back(in.crop_boxes);
    return torch::cat(parts, 1);
  };
  // The hand's position heads: X's features, the boxes, then X_H^c's features (last, so that a
  // model without them starts a new one as itself, --init).
  const auto hand_position_input = [&](std::vector<torch::Tensor> parts) {
    const auto in_x = with_boxes(std::move(parts));
    return options_.hand_position_crop ? torch::cat({in_x, fh}, 1) : in_x;
  };
  const auto hp_out = h_p->forward(hand_position_input({fx}));
  out.p_hand = image ? back_project(hp_out, kMeanDepth, tan_half) : hp_out;
  const auto wb = h_wb->forward(fh);
  out.w_hand = rotation_from_6d(wb.slice(1, 0, 6));
  out.beta = wb.slice(1, 6, 27);

  // The object predictor takes the given hand estimates (training) or the network's own.
  const auto fo = object_trunk->forward(in.object_only);
  const auto foc = object_crop_trunk->forward(in.object_crop);
  torch::Tensor ow_in = foc, anchor;
  std::vector<torch::Tensor> op_parts = {fo};
  const bool relative = options_.object_uses_hand && options_.object_position_relative;
  // Of the hand input, and of o_p's output when it is a metric offset.
  const double unit = relative || image ? kDecimetre : 1.0;
  if (options_.object_uses_hand) {
    torch::Tensor hp, hw;
    if (options_.hand_as_joints) {
      if (in.keypoints.defined()) {
        hp = hw = in.keypoints;
      } else if (in.keypoints_of) {
        hp = hw = in.keypoints_of(out.p_hand.detach(), out.w_hand.detach(), out.beta.detach());
      } else {
        throw std::invalid_argument("HOPS H-JP ablation: keypoints or keypoints_of required");
      }
    } else {
      hp = in.p_hand.defined() ? in.p_hand : out.p_hand.detach();
      hw = flat(in.w_hand.defined() ? in.w_hand : out.w_hand.detach());
    }
    anchor = options_.hand_as_joints ? hp.slice(1, 0, 3) : hp;  // p_H, or the wrist joint
    op_parts.push_back(hp * unit);
    if (position_reads_hand_rotation(options_)) op_parts.push_back(hw);
    ow_in = torch::cat({foc, hw}, 1);
  }
  const auto op_in = with_boxes(op_parts);
  if (image) {
    const auto y = o_p->forward(op_in);
    out.p_object = relative ? back_project(y, anchor.slice(1, 2, 3), tan_half)
                            : back_project(y, kMeanDepth, tan_half);
  } else {
    out.p_object = o_p->forward(op_in) / unit;
    if (relative) out.p_object = out.p_object + anchor;
  }
  out.w_object = rotation_from_6d(o_w->forward(ow_in));
  out.shape = F::normalize(o_m->forward(foc), F::NormalizeFuncOptions().dim(1));

  if (options_.hand_refinement) {
    const auto y = h_p_refine->forward(hand_position_input({fx, out.p_object * unit}));
    out.p_hand_refined = image ? back_project(y, kMeanDepth, tan_half) : y;
    const auto wb2 = h_wb_refine->forward(torch::cat({fh, flat(out.w_object)}, 1));
    out.w_hand_refined = rotation_from_6d(wb2.slice(1, 0, 6));
    out.beta_refined = wb2.slice(1, 6, 27);
  } else {
    out.p_hand_refined = out.p_hand;
    out.w_hand_refined = out.w_hand;
    out.beta_refined = out.beta;
  }
  return out;
}

torch::Tensor HopsNetImpl::encode_voxels(const torch::Tensor& voxels) {
  namespace F = torch::nn::functional;
  return F::normalize(voxel_head->forward(voxel_trunk->forward(voxels)),
                      F::NormalizeFuncOptions().dim(1));
}

torch::Tensor HopsNetImpl::match_logits(const torch::Tensor& image_embedding,
                                        const torch::Tensor& voxel_embedding) {
  return match_scale * torch::mm(image_embedding, voxel_embedding.t()) + match_bias;
}

}  // namespace tograsp::nets
