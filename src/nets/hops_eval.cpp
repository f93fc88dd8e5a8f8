#include "tograsp/nets/hops_eval.hpp"

#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/hops_train.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;

double hp_error_mm(const hand::Keypoints& p, const hand::Keypoints& t) {
  double sum = 0;
  for (int k = 0; k < hand::kKeypoints; ++k) sum += ((p[k] - p[0]) - (t[k] - t[0])).norm();
  return 1000 * sum / hand::kKeypoints;
}

double joint_mae_deg(const hand::Beta& p, const hand::Beta& t) {
  return (p - t).cwiseAbs().mean() * 180 / M_PI;
}

double position_mae_mm(const Eigen::Vector3d& p, const Eigen::Vector3d& t) {
  return 1000 * (p - t).cwiseAbs().mean();
}

namespace {
Eigen::Matrix3d matrix(const torch::Tensor& t, int64_t i) {
  const auto m = t[i].to(torch::kFloat64).contiguous();
  Eigen::Matrix3d r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = m[a][b].item<double>();
  return r;
}
Eigen::Vector3d vector(const torch::Tensor& t, int64_t i) {
  return {t[i][0].item<double>(), t[i][1].item<double>(), t[i][2].item<double>()};
}
}  // namespace

std::map<std::string, HopsMetrics> evaluate_hops(const EvalOptions& o) {
  const HopsOptions net_options = checkpoint_options(o.model / "last.pt");
  const nlohmann::json manifest = dataset::read_manifest(o.data);
  const auto reg = objects::CategoryRegistry::builtin();
  HopsNet net(net_options);
  load_checkpoint(o.model / "last.pt", net, reg.names());
  net->eval();
  torch::NoGradGuard no_grad;

  // Precomputed delta(M_V) of every library mesh, per category.
  const auto lib = objects::Library::open(manifest.at("sources").at("library").get<std::string>());
  struct Candidates {
    std::vector<std::string> ids;
    std::vector<geometry::VoxelGrid> grids;
    torch::Tensor embedding;
  };
  std::map<std::string, Candidates> candidates;
  for (const auto& e : lib.entries()) {
    auto& c = candidates[e.category];
    c.ids.push_back(e.id);
    c.grids.push_back(lib.load_voxels(e));
  }
  for (auto& [cat, c] : candidates) {
    std::vector<torch::Tensor> grids;
    for (const auto& g : c.grids) grids.push_back(voxel_tensor(g));
    c.embedding = net->encode_voxels(torch::stack(grids));
  }

  const hand::HandModel hand(grasp::builtin_hand_config().hand_length);
  dataset::ReaderOptions ro;
  ro.split = o.split;
  ro.shuffle = false;
  ro.batch_size = 16;
  dataset::Reader reader(o.data, ro);
  reader.start_epoch(0);
  std::map<std::string, HopsMetrics> sums;
  dataset::Batch b;
  while (reader.next(b)) {
    HopsInput in = to_input(b);
    const HopsTargets t = to_targets(b);
    if (net_options.hand_as_joints) in.keypoints = t.keypoints;
    const HopsOutput out = net->forward(in);
    for (int i = 0; i < b.size; ++i) {
      const auto& cat = reg.get(b.category[i]);
      HopsMetrics m;
      m.samples = 1;
      m.object_position_mm = position_mae_mm(vector(out.p_object, i), vector(t.p_object, i));
      m.object_orientation_deg = geometry::orientation_error_deg(
          matrix(out.w_object, i), matrix(t.w_object, i), cat.symmetry);
      const auto& c = candidates.at(b.category[i]);
      const auto scores = net->match_logits(out.shape.slice(0, i, i + 1), c.embedding);
      const int best = static_cast<int>(scores.argmax(1).item<int64_t>());
      const auto truth = std::find(c.ids.begin(), c.ids.end(), b.mesh_id[i]);
      if (truth == c.ids.end())
        throw InputError(lib.dir().string(), b.category[i] + "/" + b.mesh_id[i],
                         "the dataset's mesh");
      m.shape_f1 = geometry::f1_score(c.grids[best], c.grids[truth - c.ids.begin()]);
      hand::Beta beta_p, beta_t;
      for (int k = 0; k < hand::kJoints; ++k) {
        beta_p[k] = out.beta_refined[i][k].item<double>();
        beta_t[k] = t.beta[i][k].item<double>();
      }
      const Eigen::Vector3d ph = vector(out.p_hand_refined, i), pt = vector(t.p_hand, i);
      const Eigen::Matrix3d wh = matrix(out.w_hand_refined, i), wt = matrix(t.w_hand, i);
      m.hand_position_mm = position_mae_mm(ph, pt);
      m.hand_orientation_deg = geometry::euler_mae_deg(wh, wt);
      m.joint_mae_deg = joint_mae_deg(hand::HandModel::clamp(beta_p), beta_t);
      m.hp_error_mm = hp_error_mm(
          hand::posed_keypoints(hand, geometry::make_pose(wh, ph), hand::HandModel::clamp(beta_p)),
          hand::posed_keypoints(hand, geometry::make_pose(wt, pt), beta_t));
      for (const std::string& key : {b.category[i], std::string("all")}) {
        HopsMetrics& s = sums[key];
        s.samples += 1;
        s.object_position_mm += m.object_position_mm;
        s.object_orientation_deg += m.object_orientation_deg;
        s.shape_f1 += m.shape_f1;
        s.hand_position_mm += m.hand_position_mm;
        s.hand_orientation_deg += m.hand_orientation_deg;
        s.joint_mae_deg += m.joint_mae_deg;
        s.hp_error_mm += m.hp_error_mm;
      }
    }
  }
  for (auto& [k, s] : sums) {
    const double n = s.samples;
    s.object_position_mm /= n, s.object_orientation_deg /= n, s.shape_f1 /= n;
    s.hand_position_mm /= n, s.hand_orientation_deg /= n, s.joint_mae_deg /= n, s.hp_error_mm /= n;
  }
  return sums;
}

}  // namespace tograsp::nets
