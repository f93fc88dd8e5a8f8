#include "tograsp/nets/hops_eval.hpp"

#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/nets/hops_losses.hpp"
#include "tograsp/nets/hops_predict.hpp"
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
HandMetrics hand_metrics(const hand::HandModel& model, const geometry::Pose& T, const hand::Beta& b,
                         const geometry::Pose& T_true, const hand::Beta& b_true) {
  HandMetrics m;
  m.position_mm = position_mae_mm(T.translation(), T_true.translation());
  m.orientation_deg = geometry::euler_mae_deg(T.linear(), T_true.linear());
  m.joint_mae_deg = joint_mae_deg(b, b_true);
  m.hp_error_mm =
      hp_error_mm(hand::posed_keypoints(model, T, b), hand::posed_keypoints(model, T_true, b_true));
  return m;
}

void accumulate(HandMetrics& sum, const HandMetrics& m) {
  sum.position_mm += m.position_mm;
  sum.orientation_deg += m.orientation_deg;
  sum.joint_mae_deg += m.joint_mae_deg;
  sum.hp_error_mm += m.hp_error_mm;
}

void divide(HandMetrics& m, double n) {
  m.position_mm /= n, m.orientation_deg /= n, m.joint_mae_deg /= n, m.hp_error_mm /= n;
}

template <int N>
Eigen::Matrix<double, N, 1> numbers(const std::vector<float>& v, int i) {
  return Eigen::Map<const Eigen::Matrix<float, N, 1>>(v.data() + N * i).template cast<double>();
}
geometry::Pose pose(const std::vector<float>& w, const std::vector<float>& p, int i) {
  const Eigen::Matrix<double, 9, 1> r = numbers<9>(w, i);
  return geometry::make_pose(
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data()), numbers<3>(p, i));
}
}  // namespace

std::map<std::string, HopsMetrics> evaluate_hops(const HopsEvalOptions& o, std::string* samples) {
  checkpoint_options(o.model / "last.pt");  // a missing model is named before the dataset
  const nlohmann::json manifest = dataset::read_manifest(o.data);
  const auto reg = objects::CategoryRegistry::builtin();
  const HopsPredictor predictor(
      o.model,
      o.library.empty() ? fs::path(manifest.at("sources").at("library").get<std::string>())
                        : o.library,
      o.retrieval_temperature);
  dataset::ReaderOptions ro;
  ro.split = o.split;
  ro.shuffle = false;
  ro.batch_size = 16;
  dataset::Reader reader(o.data, ro);
  reader.start_epoch(0);
  std::map<std::string, HopsMetrics> sums;
  // The samples' own meshes, of any split (held-out ones are not retrieval candidates).
  std::map<std::string, geometry::VoxelGrid> truth;
  const auto truth_grid = [&](const std::string& id) -> const geometry::VoxelGrid& {
    auto it = truth.find(id);
    if (it == truth.end())
      it = truth.emplace(id, predictor.library().load_voxels(predictor.library().entry(id))).first;
    return it->second;
  };
  dataset::Batch b;
  while (reader.next(b)) {
    const auto predictions = predictor.predict(b, b.category, o.true_hand);
    for (int i = 0; i < b.size; ++i) {
      const HopsPrediction& r = predictions[i];
      const auto& cat = reg.get(b.category[i]);
      const geometry::Pose T_object = pose(b.w_object, b.p_object, i),
                           T_hand = pose(b.w_hand, b.p_hand, i);
      const hand::Beta beta = numbers<hand::kJoints>(b.beta, i);
      HopsMetrics m;
      m.object_position_mm =
          position_mae_mm(r.T_camera_object.translation(), T_object.translation());
      m.object_orientation_deg = geometry::orientation_error_deg(r.T_camera_object.linear(),
                                                                 T_object.linear(), cat.symmetry);
      m.object_reversed =
          geometry::reversed_main_axis(r.T_camera_object.linear(), T_object.linear(), cat.symmetry);
      m.shape_f1 =
          geometry::f1_score(predictor.voxels(r.category, r.mesh_id), truth_grid(b.mesh_id[i]));
      m.hand =
          hand_metrics(predictor.hand(), r.T_camera_hand_refined, r.beta_refined, T_hand, beta);
      m.hand_without_object = hand_metrics(predictor.hand(), r.T_camera_hand, r.beta, T_hand, beta);
      if (samples) {
        *samples +=
            nlohmann::json{
                {"category", b.category[i]},
                {"mesh", b.mesh_id[i]},
                {"object_position_mm", m.object_position_mm},
                {"object_orientation_deg", m.object_orientation_deg},
                {"object_reversed", m.object_reversed > 0},
                {"object_crop_px", b.image_size * std::exp(b.crop_boxes[6 * i + 5])},
                {"main_axis_deg", geometry::main_axis_angle_deg(r.T_camera_object.linear(),
                                                                T_object.linear(), cat.symmetry)},
                {"shape_f1", m.shape_f1},
                {"W_O", geometry::rotation_to_json(r.T_camera_object.linear())},
                {"W_O_true", geometry::rotation_to_json(T_object.linear())},
                {"hand_position_mm", m.hand.position_mm},
                {"joint_mae_deg", m.hand.joint_mae_deg}}
                .dump() +
            "\n";
      }
      for (const std::string& key : {b.category[i], std::string("all")}) {
        HopsMetrics& s = sums[key];
        s.samples += 1;
        s.object_position_mm += m.object_position_mm;
        s.object_orientation_deg += m.object_orientation_deg;
        s.shape_f1 += m.shape_f1;
        s.object_reversed += m.object_reversed;
        accumulate(s.hand, m.hand);
        accumulate(s.hand_without_object, m.hand_without_object);
      }
    }
  }
  for (auto& [k, s] : sums) {
    const double n = s.samples;
    s.object_position_mm /= n, s.object_orientation_deg /= n, s.shape_f1 /= n,
        s.object_reversed /= n;
    divide(s.hand, n);
    divide(s.hand_without_object, n);
  }
  return sums;
}

}  // namespace tograsp::nets
