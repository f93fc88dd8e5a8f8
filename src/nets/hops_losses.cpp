#include "tograsp/nets/hops_losses.hpp"

#include "checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/ik.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;

namespace {
torch::Tensor from(const std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).clone();
}

nlohmann::json options_json(const HopsOptions& o) {
  return {{"image_size", o.image_size},
          {"crop_size", o.crop_size},
          {"voxel_size", o.voxel_size},
          {"embedding", o.embedding},
          {"fov_deg", o.fov_deg},
          {"object_uses_hand", o.object_uses_hand},
          {"hand_refinement", o.hand_refinement},
          {"hand_as_joints", o.hand_as_joints},
          {"object_position_relative", o.object_position_relative},
          {"image_positions", o.image_positions},
          {"crop_boxes", o.crop_boxes},
          {"position_hand_rotation", o.position_hand_rotation},
          {"hand_position_crop", o.hand_position_crop}};
}
}  // namespace

HopsInput to_input(const dataset::Batch& b) {
  const int64_t n = b.size, s = b.image_size, c = b.crop_size;
  HopsInput in;
  in.x = from(b.x, {n, 3, s, s});
  in.hand_crop = from(b.hand_crop, {n, 3, c, c});
  in.object_only = from(b.object_only, {n, 3, s, s});
  in.object_crop = from(b.object_crop, {n, 3, c, c});
  if (!b.crop_boxes.empty()) {
    if (b.crop_boxes.size() != static_cast<std::size_t>(6 * n))
      throw InputError("HOPS batch", "crop_boxes",
                       fmt::format("6 numbers for each of {} samples", n));
    in.crop_boxes = from(b.crop_boxes, {n, 6});
  }
  return in;
}

HopsTargets to_targets(const dataset::Batch& b) {
  const int64_t n = b.size;
  HopsTargets t;
  t.p_hand = from(b.p_hand, {n, 3});
  t.w_hand = from(b.w_hand, {n, 3, 3});
  t.beta = from(b.beta, {n, 21});
  t.keypoints = from(b.keypoints, {n, 63});
  t.p_object = from(b.p_object, {n, 3});
  t.w_object = from(b.w_object, {n, 3, 3});
  t.category = b.category;
  return t;
}

torch::Tensor hand_keypoints(const hand::HandModel& hand, const torch::Tensor& p_hand,
                             const torch::Tensor& w_hand, const torch::Tensor& beta) {
  const auto p = p_hand.to(torch::kFloat64).contiguous(),
             w = w_hand.to(torch::kFloat64).contiguous(), b = beta.to(torch::kFloat64).contiguous();
  const int64_t n = p.size(0);
  auto out = torch::empty({n, 3 * hand::kKeypoints}, torch::kFloat32);
  auto o = out.accessor<float, 2>();
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(w[i].data_ptr<double>());
    const Eigen::Map<const Eigen::Vector3d> t(p[i].data_ptr<double>());
    const Eigen::Map<const hand::Beta> angles(b[i].data_ptr<double>());
    const hand::Keypoints k =
        hand::posed_keypoints(hand, geometry::make_pose(r, t), hand::HandModel::clamp(angles));
    for (int j = 0; j < hand::kKeypoints; ++j)
      for (int a = 0; a < 3; ++a) o[i][3 * j + a] = static_cast<float>(k[j][a]);
  }
  return out;
}

torch::Tensor rotate_keypoints(const torch::Tensor& keypoints, const torch::Tensor& p_hand,
                               const torch::Tensor& w_hand, const torch::Tensor& noisy_w_hand) {
  const int64_t n = keypoints.size(0);
  const auto r = torch::bmm(noisy_w_hand, w_hand.transpose(1, 2));  // R = W' W^T
  const auto local = keypoints.reshape({n, hand::kKeypoints, 3}) - p_hand.unsqueeze(1);
  return (torch::bmm(local, r.transpose(1, 2)) + p_hand.unsqueeze(1)).reshape({n, -1});
}

std::vector<int64_t> object_samples(const std::vector<std::string>& categories) {
  std::vector<int64_t> with;
  for (std::size_t i = 0; i < categories.size(); ++i)
    if (!categories[i].empty()) with.push_back(static_cast<int64_t>(i));
  return with;
}

HopsLosses hops_losses(const HopsOutput& out, const HopsTargets& t,
                       const std::function<geometry::Symmetry(const std::string&)>& symmetry_of,
                       double position_weight) {
  HopsLosses l;
  l.hand = position_weight * torch::mse_loss(out.p_hand, t.p_hand) +
           torch::mse_loss(out.w_hand, t.w_hand) + torch::mse_loss(out.beta, t.beta);
  // The object and the object-informed refinement only where there is an object.
  const std::vector<int64_t> with = object_samples(t.category);
  l.object = l.refined = torch::zeros({}, torch::kFloat32);
  if (!with.empty()) {
    const auto idx = torch::tensor(with, torch::kLong);
    auto pick = [&](const torch::Tensor& x) { return x.index_select(0, idx); };
    l.refined = position_weight * torch::mse_loss(pick(out.p_hand_refined), pick(t.p_hand)) +
                torch::mse_loss(pick(out.w_hand_refined), pick(t.w_hand)) +
                torch::mse_loss(pick(out.beta_refined), pick(t.beta));
    // Orientation with each sample's category representation, batched per representation:
    // the mean over samples of each sample's MSE.
    std::map<std::pair<bool, int>, std::vector<int64_t>> groups;
    for (const int64_t i : with) {
      const geometry::Symmetry s = symmetry_of(t.category[static_cast<std::size_t>(i)]);
      groups[{s.kind == geometry::Symmetry::Kind::kAxial, s.axis}].push_back(i);
    }
    torch::Tensor orientation = torch::zeros({}, torch::kFloat32);
    for (const auto& [key, members] : groups) {
      const auto g = torch::tensor(members, torch::kLong);
      orientation =
          orientation +
          torch::mse_loss(
              orientation_representation(out.w_object.index_select(0, g), key.first, key.second),
              orientation_representation(t.w_object.index_select(0, g), key.first, key.second)) *
              static_cast<double>(members.size());
    }
    l.object = position_weight * torch::mse_loss(pick(out.p_object), pick(t.p_object)) +
               orientation / static_cast<double>(with.size());
  }
  l.total = l.hand + l.object + l.refined;
  return l;
}

void save_checkpoint(const fs::path& file, HopsNet& net, const std::vector<std::string>& categories,
                     int epoch) {
  const nlohmann::json meta = {{"format", kCheckpointFormat},
                               {"network", "hops"},
                               {"options", options_json(net->options())},
                               {"categories", categories},
                               {"epoch", epoch}};
  core::write_file_atomic(file, torch_bytes(net));
  core::write_file_atomic(fs::path(file.string() + ".json"), meta.dump(1) + "\n");
}

namespace {
// The network options of a checkpoint description; options absent from older checkpoints take
// their old meaning.
HopsOptions options_from(const nlohmann::json& meta, const fs::path& meta_file) {
  try {
    const auto& j = meta.at("options");
    // An option this build does not know changes the network: refuse it rather than load
    // weights of other shapes.
    const nlohmann::json known = options_json(HopsOptions{});
    for (const auto& [key, value] : j.items())
      if (!known.contains(key))
        throw InputError(meta_file.string(), "options/" + key,
                         "options this tograsp knows (a newer tograsp wrote this model)");
    HopsOptions o;
    o.image_size = j.at("image_size");
    o.crop_size = j.at("crop_size");
    o.voxel_size = j.at("voxel_size");
    o.embedding = j.at("embedding");
    o.fov_deg = j.at("fov_deg");
    o.object_uses_hand = j.at("object_uses_hand");
    o.hand_refinement = j.at("hand_refinement");
    o.hand_as_joints = j.at("hand_as_joints");
    o.object_position_relative = j.value("object_position_relative", false);
    o.image_positions = j.value("image_positions", false);
    o.crop_boxes = j.value("crop_boxes", false);
    o.position_hand_rotation = j.value("position_hand_rotation", false);
    o.hand_position_crop = j.value("hand_position_crop", false);
    return o;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_file.string(), "options",
                     std::string("the network options (") + e.what() + ")");
  }
}
}  // namespace

HopsOptions checkpoint_options(const fs::path& file) {
  const fs::path meta_file = file.string() + ".json";
  if (!fs::exists(meta_file))
    throw InputError(meta_file.string(), "",
                     std::string("a HOPS checkpoint description") + kModelHint);
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::read_file(meta_file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_file.string(), "options",
                     std::string("the network options (") + e.what() + ")");
  }
  return options_from(meta, meta_file);
}

Eigen::Matrix3d matrix_at(const torch::Tensor& t, int64_t i) {
  const auto m = t[i].to(torch::kFloat64).contiguous();
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data_ptr<double>());
}

torch::Tensor voxel_tensor(const geometry::VoxelGrid& g) {
  auto t = torch::empty({1, g.n(), g.n(), g.n()}, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (std::size_t k = 0; k < g.occupancy.size(); ++k) p[k] = g.occupancy[k];
  return t;
}

int load_checkpoint(const fs::path& file, HopsNet& net,
                    const std::vector<std::string>& categories) {
  const fs::path meta_file = file.string() + ".json";
  const nlohmann::json meta = read_checkpoint_meta(file, "hops", kCheckpointFormat, "HOPS");
  if (options_json(options_from(meta, meta_file)) != options_json(net->options())) {
    throw InputError(meta_file.string(), "options",
                     "the network options of this run: " + options_json(net->options()).dump());
  }
  if (meta.value("categories", nlohmann::json()) != nlohmann::json(categories)) {
    throw InputError(meta_file.string(), "categories",
                     "the categories of this run: " + nlohmann::json(categories).dump());
  }
  try {
    torch::load(net, file.string());
  } catch (const c10::Error& e) {
    throw InputError(file.string(), "weights",
                     std::string("weights that fit the network") + kModelHint);
  }
  return meta.value("epoch", 0);
}

std::pair<int, int> init_from_checkpoint(const std::vector<fs::path>& files, HopsNet& net,
                                         const std::vector<std::string>& categories) {
  if (files.empty()) throw InputError("--init", "", "at least one model directory");
  const HopsOptions options = checkpoint_options(files[0]);
  // The mean of the models' floating-point tensors (weight averaging along one training run,
  // Izmailov et al. 2018); integer buffers (batch-norm step counts) are the first model's.
  std::map<std::string, torch::Tensor> from;
  torch::NoGradGuard no_grad;
  const auto add = [&from](const std::string& name, const torch::Tensor& t) {
    const auto it = from.find(name);
    if (it == from.end())
      from[name] = t.is_floating_point() ? t.to(torch::kFloat64, false, true) : t.clone();
    else if (t.is_floating_point())
      it->second.add_(t.to(torch::kFloat64));
  };
  for (const auto& file : files) {
    if (file != files[0] && options_json(checkpoint_options(file)) != options_json(options))
      throw InputError(file.string() + ".json", "options",
                       "the network options of " + files[0].string() +
                           " (only models of one network are averaged)");
    HopsNet source(options);
    load_checkpoint(file, source, categories);
    for (const auto& p : source->named_parameters()) add(p.key(), p.value());
    for (const auto& b : source->named_buffers()) add(b.key(), b.value());
  }
  for (auto& [name, t] : from)
    if (t.is_floating_point()) t.div_(static_cast<double>(files.size()));
  int copied = 0, kept = 0;
  auto copy = [&](const std::string& name, torch::Tensor& to) {
    const auto it = from.find(name);
    if (it == from.end() || it->second.dim() != to.dim()) {
      ++kept;
    } else if (it->second.sizes() == to.sizes()) {
      to.copy_(it->second);
      ++copied;
    } else if (to.dim() == 2 && it->second.size(0) == to.size(0)) {
      // A linear layer whose inputs were added or dropped at the end (the crop boxes, the hand):
      // the inputs both have keep their weights, added ones start at zero, so the new network
      // starts as the old one.
      const int64_t common = std::min(to.size(1), it->second.size(1));
      to.zero_();
      to.slice(1, 0, common).copy_(it->second.slice(1, 0, common));
      ++copied;
    } else {
      ++kept;
    }
  };
  for (auto& p : net->named_parameters()) copy(p.key(), p.value());
  for (auto& b : net->named_buffers()) copy(b.key(), b.value());
  return {copied, kept};
}

}  // namespace tograsp::nets
