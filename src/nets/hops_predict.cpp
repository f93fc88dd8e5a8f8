#include "tograsp/nets/hops_predict.hpp"

#include <map>

#include "tograsp/core/error.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/hops_losses.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;

namespace {
Eigen::Vector3d vector(const torch::Tensor& t, int64_t i) {
  const auto v = t[i].to(torch::kFloat64).contiguous();
  return Eigen::Map<const Eigen::Vector3d>(v.data_ptr<double>());
}
hand::Beta angles(const torch::Tensor& t, int64_t i) {
  const auto v = t[i].to(torch::kFloat64).contiguous();
  return hand::HandModel::clamp(Eigen::Map<const hand::Beta>(v.data_ptr<double>()));
}
}  // namespace

struct HopsPredictor::Impl {
  HopsOptions options;
  HopsNet net{nullptr};
  hand::HandModel hand{grasp::builtin_hand_config().hand_length};
  objects::Library library;
  struct Candidates {
    std::vector<std::string> ids;
    std::vector<geometry::VoxelGrid> grids;
    torch::Tensor embedding;  // M x E
    std::vector<double> f1;   // M x M voxel F1 between the candidates (with a temperature)
  };
  std::map<std::string, Candidates> candidates;
  double temperature;

  Impl(const fs::path& model, const fs::path& lib, double retrieval_temperature)
      : options(checkpoint_options(model / "last.pt")),
        library(objects::Library::open(lib)),
        temperature(retrieval_temperature) {
    if (!(temperature >= 0))
      throw InputError("retrieval temperature", std::to_string(temperature), "0 or more");
    net = HopsNet(options);
    load_checkpoint(model / "last.pt", net, objects::CategoryRegistry::builtin().names());
    net->eval();
    torch::NoGradGuard no_grad;
    // Held-out meshes are never retrieved: a novel object's own mesh is not a candidate.
    for (const auto& e : library.entries()) {
      if (e.split == "test") continue;
      auto& c = candidates[e.category];
      c.ids.push_back(e.id);
      c.grids.push_back(library.load_voxels(e));
    }
    for (auto& [cat, c] : candidates) {
      std::vector<torch::Tensor> grids;
      for (const auto& g : c.grids) grids.push_back(voxel_tensor(g));
      c.embedding = net->encode_voxels(torch::stack(grids));
      if (temperature > 0) c.f1 = geometry::pairwise_f1(c.grids);
    }
  }
};

HopsPredictor::HopsPredictor(const fs::path& model, const fs::path& library,
                             double retrieval_temperature)
    : impl_(std::make_unique<Impl>(model, library, retrieval_temperature)) {}
HopsPredictor::~HopsPredictor() = default;

const HopsOptions& HopsPredictor::options() const {
  return impl_->options;
}
render::Camera HopsPredictor::camera() const {
  return render::Camera::with_fov(impl_->options.image_size, impl_->options.image_size,
                                  impl_->options.fov_deg * M_PI / 180);
}

HopsPrediction for_camera(const HopsPrediction& p, const render::Camera& trained,
                          const render::Camera& actual) {
  auto move = [&](geometry::Pose& T) {
    const Eigen::Vector3d t = T.translation();
    const double u = trained.fx * t.x() / t.z() + trained.cx,
                 v = trained.fy * t.y() / t.z() + trained.cy;
    const double z = t.z() * actual.fx / trained.fx;
    T.translation() =
        Eigen::Vector3d((u - actual.cx) * z / actual.fx, (v - actual.cy) * z / actual.fy, z);
  };
  HopsPrediction out = p;
  move(out.T_camera_hand);
  move(out.T_camera_hand_refined);
  move(out.T_camera_object);
  return out;
}

const hand::HandModel& HopsPredictor::hand() const {
  return impl_->hand;
}
const objects::Library& HopsPredictor::library() const {
  return impl_->library;
}

HopsPrediction HopsPredictor::predict_image(const cv::Mat& image, const cv::Mat& mask,
                                            const cv::Rect& hand_box, double fov_deg,
                                            const std::string& category,
                                            dataset::NetworkInput* input) const {
  if (!(fov_deg >= 5 && fov_deg <= 150))
    throw core::InputError("fov", std::to_string(fov_deg), "5 to 150 degrees");
  const HopsOptions& o = impl_->options;
  const auto n = dataset::network_input(
      image, mask, hand_box, render::Camera::with_fov(image.cols, image.rows, fov_deg * M_PI / 180),
      o.image_size, o.crop_size);
  dataset::Batch batch;
  batch.size = 1, batch.image_size = o.image_size, batch.crop_size = o.crop_size;
  dataset::append_images(batch, n.x, n.hand_crop, n.object_only, n.object_crop, n.hand_box,
                         n.object_box);
  const HopsPrediction p = for_camera(predict(batch, {category})[0], camera(), n.camera);
  if (input) *input = n;
  return p;
}

std::vector<HopsPrediction> HopsPredictor::predict(const dataset::Batch& b,
                                                   const std::vector<std::string>& categories,
                                                   bool true_hand) const {
  const HopsOptions& o = impl_->options;
  if (b.image_size != o.image_size || b.crop_size != o.crop_size) {
    throw InputError("HOPS input", "image sizes",
                     std::to_string(o.image_size) + " px images and " +
                         std::to_string(o.crop_size) + " px crops, as the model was trained");
  }
  if (categories.size() != static_cast<std::size_t>(b.size))
    throw InputError("HOPS input", "categories", "one per sample");
  torch::NoGradGuard no_grad;
  HopsInput in = to_input(b);
  const hand::HandModel& hand = impl_->hand;
  in.keypoints_of = [&hand](const torch::Tensor& p, const torch::Tensor& w,
                            const torch::Tensor& beta) { return hand_keypoints(hand, p, w, beta); };
  if (true_hand) {
    const HopsTargets t = to_targets(b);
    in.p_hand = t.p_hand, in.w_hand = t.w_hand, in.keypoints = t.keypoints;
  }
  const HopsOutput out = impl_->net->forward(in);
  std::vector<HopsPrediction> result(b.size);
  for (int i = 0; i < b.size; ++i) {
    HopsPrediction& r = result[i];
    r.T_camera_hand = geometry::make_pose(matrix_at(out.w_hand, i), vector(out.p_hand, i));
    r.beta = angles(out.beta, i);
    r.T_camera_hand_refined =
        geometry::make_pose(matrix_at(out.w_hand_refined, i), vector(out.p_hand_refined, i));
    r.beta_refined = angles(out.beta_refined, i);
    r.T_camera_object = geometry::make_pose(matrix_at(out.w_object, i), vector(out.p_object, i));
    const auto c = impl_->candidates.find(categories[i]);
    if (c == impl_->candidates.end()) {
      throw InputError(impl_->library.dir().string(), "category " + categories[i],
                       "at least one mesh of the category to retrieve from");
    }
    const auto logits =
        impl_->net->match_logits(out.shape.slice(0, i, i + 1), c->second.embedding)[0];
    const torch::Tensor l = logits.to(torch::kFloat64).contiguous();
    const std::vector<double> values(l.data_ptr<double>(), l.data_ptr<double>() + l.numel());
    r.category = categories[i];
    r.mesh_id = c->second.ids[expected_f1_choice(values, c->second.f1, impl_->temperature)];
    r.probability = 1 / (1 + std::exp(-*std::max_element(values.begin(), values.end())));
  }
  return result;
}

const geometry::VoxelGrid& HopsPredictor::voxels(const std::string& category,
                                                 const std::string& id) const {
  const auto c = impl_->candidates.find(category);
  if (c != impl_->candidates.end()) {
    const auto it = std::find(c->second.ids.begin(), c->second.ids.end(), id);
    if (it != c->second.ids.end()) return c->second.grids[it - c->second.ids.begin()];
  }
  throw InputError(impl_->library.dir().string(), category + "/" + id, "a mesh of the library");
}

std::size_t expected_f1_choice(const std::vector<double>& logits, const std::vector<double>& f1,
                               double temperature) {
  const std::size_t m = logits.size();
  if (m == 0 || (temperature > 0 && f1.size() != m * m))
    throw InputError("retrieval",
                     std::to_string(m) + " logits and " + std::to_string(f1.size()) + " F1 values",
                     "at least one candidate and an M x M F1 matrix");
  const auto top =
      static_cast<std::size_t>(std::max_element(logits.begin(), logits.end()) - logits.begin());
  if (temperature <= 0) return top;
  // The posterior's normalisation does not move the argmax: left out.
  std::vector<double> p(m);
  for (std::size_t k = 0; k < m; ++k) p[k] = std::exp((logits[k] - logits[top]) / temperature);
  std::size_t best = 0;
  double best_value = -1;
  for (std::size_t j = 0; j < m; ++j) {
    double e = 0;
    for (std::size_t k = 0; k < m; ++k) e += f1[j * m + k] * p[k];
    if (e > best_value) best_value = e, best = j;
  }
  return best;
}

}  // namespace tograsp::nets
