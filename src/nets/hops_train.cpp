#include "tograsp/nets/hops_train.hpp"

#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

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
          {"object_uses_hand", o.object_uses_hand},
          {"hand_refinement", o.hand_refinement},
          {"hand_as_joints", o.hand_as_joints}};
}
}  // namespace

HopsInput to_input(const dataset::Batch& b) {
  const int64_t n = b.size, s = b.image_size, c = b.crop_size;
  HopsInput in;
  in.x = from(b.x, {n, 3, s, s});
  in.hand_crop = from(b.hand_crop, {n, 3, c, c});
  in.object_only = from(b.object_only, {n, 3, s, s});
  in.object_crop = from(b.object_crop, {n, 3, c, c});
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

HopsLosses hops_losses(const HopsOutput& out, const HopsTargets& t,
                       const std::function<geometry::Symmetry(const std::string&)>& symmetry_of) {
  HopsLosses l;
  l.hand = torch::mse_loss(out.p_hand, t.p_hand) + torch::mse_loss(out.w_hand, t.w_hand) +
           torch::mse_loss(out.beta, t.beta);
  l.refined = torch::mse_loss(out.p_hand_refined, t.p_hand) +
              torch::mse_loss(out.w_hand_refined, t.w_hand) +
              torch::mse_loss(out.beta_refined, t.beta);
  // Orientation per sample with its category's representation.
  torch::Tensor orientation = torch::zeros({}, torch::kFloat32);
  const int64_t n = out.w_object.size(0);
  for (int64_t i = 0; i < n; ++i) {
    const geometry::Symmetry s = symmetry_of(t.category[static_cast<std::size_t>(i)]);
    const bool axial = s.kind == geometry::Symmetry::Kind::kAxial;
    orientation =
        orientation +
        torch::mse_loss(orientation_representation(out.w_object.slice(0, i, i + 1), axial, s.axis),
                        orientation_representation(t.w_object.slice(0, i, i + 1), axial, s.axis));
  }
  l.object = torch::mse_loss(out.p_object, t.p_object) +
             orientation / static_cast<double>(std::max<int64_t>(1, n));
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
  core::write_atomic_with(file, [&](const fs::path& tmp) { torch::save(net, tmp.string()); });
  core::write_file_atomic(fs::path(file.string() + ".json"), meta.dump(1) + "\n");
}

HopsOptions checkpoint_options(const fs::path& file) {
  const fs::path meta_file = file.string() + ".json";
  try {
    const auto j = nlohmann::json::parse(core::read_file(meta_file)).at("options");
    HopsOptions o;
    o.image_size = j.at("image_size");
    o.crop_size = j.at("crop_size");
    o.voxel_size = j.at("voxel_size");
    o.embedding = j.at("embedding");
    o.object_uses_hand = j.at("object_uses_hand");
    o.hand_refinement = j.at("hand_refinement");
    o.hand_as_joints = j.at("hand_as_joints");
    return o;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_file.string(), "options",
                     std::string("the network options (") + e.what() + ")");
  }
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
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::read_file(meta_file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(meta_file.string(), "",
                     std::string("a checkpoint description (") + e.what() + ")");
  }
  if (meta.value("format", -1) != kCheckpointFormat || meta.value("network", "") != "hops") {
    throw InputError(meta_file.string(), "format",
                     "a HOPS checkpoint of format " + std::to_string(kCheckpointFormat));
  }
  if (meta.value("options", nlohmann::json()) != options_json(net->options())) {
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
    throw InputError(file.string(), "weights", "weights that fit the network");
  }
  return meta.value("epoch", 0);
}

}  // namespace tograsp::nets
