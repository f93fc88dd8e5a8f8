#include "tograsp/robot/select.hpp"

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "tograsp/core/config.hpp"
#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/nets/tog.hpp"

namespace tograsp::robot {

namespace fs = std::filesystem;
using core::InputError;
using Eigen::Vector3d;

namespace {

// The pose under `key` of a robot file: 16 numbers, row-major.
geometry::Pose pose_of(const core::Config& cfg, const std::string& file, const std::string& key) {
  const auto v = cfg.get<std::vector<double>>(key);
  if (v.size() != 16) throw InputError(file, key, "16 numbers, a row-major 4 x 4 pose");
  return geometry::rigid_pose(
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data()), file, key);
}

}  // namespace

RobotConfig RobotConfig::load(const fs::path& yaml) {
  const auto cfg = core::Config::load(yaml);
  cfg.check_keys({"T_base_camera", "workspace", "approach_axis", "approach_cone_deg", "urdf",
                  "base_link", "tip_link", "T_tip_tcp"});
  RobotConfig r;
  const std::string f = yaml.string();
  if (cfg.has("T_base_camera")) r.T_base_camera = pose_of(cfg, f, "T_base_camera");
  if (cfg.has("T_tip_tcp")) r.T_tip_tcp = pose_of(cfg, f, "T_tip_tcp");
  if (cfg.has("workspace")) {
    const auto w = cfg.get<std::vector<double>>("workspace");
    if (w.size() != 6)
      throw InputError(f, "workspace", "six numbers: xmin ymin zmin xmax ymax zmax");
    r.workspace = {Vector3d(w[0], w[1], w[2]), Vector3d(w[3], w[4], w[5])};
    if (!(r.workspace.min.array() < r.workspace.max.array()).all())
      throw InputError(f, "workspace", "each minimum below its maximum");
  }
  if (cfg.has("approach_axis")) {
    const auto a = cfg.get<std::vector<double>>("approach_axis");
    if (a.size() != 3 || !(Vector3d(a[0], a[1], a[2]).norm() > 1e-9))
      throw InputError(f, "approach_axis", "a non-zero 3-vector");
    r.approach_axis = Vector3d(a[0], a[1], a[2]).normalized();
  }
  r.approach_cone_deg = cfg.get_or<double>("approach_cone_deg", r.approach_cone_deg);
  if (!(r.approach_cone_deg > 0 && r.approach_cone_deg <= 180))
    throw InputError(f, "approach_cone_deg", "an angle in (0, 180]");
  if (cfg.has("urdf")) {
    r.urdf = cfg.path("urdf");
    r.base_link = cfg.get<std::string>("base_link");
    r.tip_link = cfg.get<std::string>("tip_link");
    ArmIk check(r.urdf, r.base_link, r.tip_link);
  }
  return r;
}

struct ArmIk::Impl {
  KDL::Chain chain;
  KDL::JntArray lo, hi;
};

ArmIk::ArmIk(const fs::path& urdf, const std::string& base, const std::string& tip)
    : impl_(std::make_unique<Impl>()) {
  const std::string f = urdf.string();
  if (!fs::is_regular_file(urdf)) throw InputError(f, "", "an existing URDF file");
  const std::string text = core::read_file(urdf);
  core::check_utf8(text, f);
  const auto model = urdf::parseURDF(text);
  if (!model) throw InputError(f, "", "a valid URDF robot description");
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree))
    throw InputError(f, "", "a URDF that KDL can turn into a kinematic tree");
  if (!tree.getChain(base, tip, impl_->chain))
    throw InputError(f, "base_link " + base + ", tip_link " + tip, "links joined by a chain");
  const int n = static_cast<int>(impl_->chain.getNrOfJoints());
  if (n == 0) throw InputError(f, base + " to " + tip, "a chain with at least one joint");
  impl_->lo.resize(n), impl_->hi.resize(n);
  int j = 0;
  for (const auto& seg : impl_->chain.segments) {
    if (seg.getJoint().getType() == KDL::Joint::None) continue;
    const auto joint = model->getJoint(seg.getJoint().getName());
    const bool limited = joint && joint->limits && joint->type != urdf::Joint::CONTINUOUS;
    impl_->lo(j) = limited ? joint->limits->lower : -M_PI;
    impl_->hi(j) = limited ? joint->limits->upper : M_PI;
    ++j;
  }
}

ArmIk::~ArmIk() = default;
int ArmIk::joints() const {
  return static_cast<int>(impl_->chain.getNrOfJoints());
}

geometry::Pose ArmIk::forward(const std::vector<double>& q) const {
  KDL::JntArray a(impl_->chain.getNrOfJoints());
  for (std::size_t i = 0; i < q.size() && i < a.rows(); ++i) a(static_cast<unsigned>(i)) = q[i];
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::Frame out;
  fk.JntToCart(a, out);
  geometry::Pose T = geometry::Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = out.M(r, c);
    T.translation()(r) = out.p(r);
  }
  return T;
}

bool ArmIk::solve(const geometry::Pose& T, std::vector<double>* q) const {
  KDL::Frame goal;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) goal.M(r, c) = T.linear()(r, c);
    goal.p(r) = T.translation()(r);
  }
  KDL::ChainIkSolverPos_LMA ik(impl_->chain, 1e-6, 300);
  const unsigned n = impl_->chain.getNrOfJoints();
  core::Rng rng(1);
  // From the middle of the limits, then from fixed pseudo-random starts.
  for (int start = 0; start < 6; ++start) {
    KDL::JntArray seed(n), out(n);
    for (unsigned j = 0; j < n; ++j)
      seed(j) =
          start == 0 ? (impl_->lo(j) + impl_->hi(j)) / 2 : rng.uniform(impl_->lo(j), impl_->hi(j));
    if (ik.CartToJnt(seed, goal, out) < 0) continue;
    bool inside = true;
    std::vector<double> v(n);
    for (unsigned j = 0; j < n; ++j) {
      // Revolute joints may come back a turn away from the limits' range.
      double a = out(j);
      while (a > impl_->hi(j) + 1e-9 && a - 2 * M_PI >= impl_->lo(j) - 1e-9) a -= 2 * M_PI;
      while (a < impl_->lo(j) - 1e-9 && a + 2 * M_PI <= impl_->hi(j) + 1e-9) a += 2 * M_PI;
      inside &= a >= impl_->lo(j) - 1e-9 && a <= impl_->hi(j) + 1e-9;
      v[j] = a;
    }
    if (!inside) continue;
    const geometry::Pose F = forward(v);
    if ((F.translation() - T.translation()).norm() > 1e-3 ||
        Eigen::AngleAxisd(F.linear().transpose() * T.linear()).angle() > M_PI / 180)
      continue;
    if (q) *q = v;
    return true;
  }
  return false;
}

ObjectGrid object_grid(const Segmentation& seg) {
  if (seg.points.empty()) throw InputError("object grid", "points", "a segmented object");
  ObjectGrid o;
  const geometry::Pose T_object_camera = seg.T_camera_object.inverse();
  // Across the view (the plane perpendicular to the mean ray), in the points' principal axes.
  Vector3d ray = Vector3d::Zero();
  for (const auto& p : seg.points) ray += p.normalized();
  ray.normalize();
  const Vector3d u = ray.unitOrthogonal(), v = ray.cross(u);
  std::vector<Eigen::Vector2d> flat;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : seg.points) flat.emplace_back(p.dot(u), p.dot(v)), mean += flat.back();
  mean /= static_cast<double>(flat.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : flat) cov += (q - mean) * (q - mean).transpose();
  const Eigen::Matrix2d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors();
  // Each slice along the major axis is taken as an elliptic section as deep as it is wide: the
  // ray behind a point at offset m from the slice's centre crosses 2 sqrt(h^2 - m^2) of it.
  double lo = 1e9, hi = -1e9;
  for (const auto& q : flat)
    lo = std::min(lo, q.dot(axes.col(1))), hi = std::max(hi, q.dot(axes.col(1)));
  const double slice = std::max(0.005, (hi - lo) / 30);
  const int slices = static_cast<int>((hi - lo) / slice) + 1;
  std::vector<double> a(static_cast<std::size_t>(slices), 1e9),
      b(static_cast<std::size_t>(slices), -1e9);
  std::vector<int> slice_of(flat.size());
  for (std::size_t i = 0; i < flat.size(); ++i) {
    const int k = std::min(slices - 1, static_cast<int>((flat[i].dot(axes.col(1)) - lo) / slice));
    slice_of[i] = k;
    const double m = flat[i].dot(axes.col(0));
    a[static_cast<std::size_t>(k)] = std::min(a[static_cast<std::size_t>(k)], m);
    b[static_cast<std::size_t>(k)] = std::max(b[static_cast<std::size_t>(k)], m);
  }
  const double step = std::max(1e-3, (hi - lo) / 100);
  std::vector<Vector3d> filled;
  for (std::size_t i = 0; i < seg.points.size(); ++i) {
    const Vector3d& p = seg.points[i];
    o.points.push_back(T_object_camera * p);
    o.normals.push_back(T_object_camera.linear() * seg.normals[i]);
    filled.push_back(o.points.back());
    const auto k = static_cast<std::size_t>(slice_of[i]);
    const double h = (b[k] - a[k]) / 2, m = flat[i].dot(axes.col(0)) - (a[k] + b[k]) / 2;
    const double depth = 2 * std::sqrt(std::max(0.0, h * h - m * m));
    const Vector3d dir = p.normalized();
    for (double t = step; t <= depth; t += step) {
      const Vector3d q = p + t * dir;
      if (seg.has_table && seg.table.head<3>().dot(q) + seg.table[3] < seg.rest_height) break;
      filled.push_back(T_object_camera * q);
    }
  }
  Eigen::AlignedBox3d box;
  for (const auto& p : filled) box.extend(p);
  o.grid = geometry::voxelize_points(filled, geometry::fit_frame(box));
  return o;
}

TogModels load_tog_models(const fs::path& models, const grasp::Gripper& gripper,
                          const std::string& togt_name) {
  const std::string togs_name = gripper.folder("togs");
  auto togt = std::make_shared<const nets::TogModel>(models / togt_name);
  auto togs = std::make_shared<const nets::TogModel>(models / togs_name);
  if (togt->kind() != nets::TogKind::kTask || togs->kind() != nets::TogKind::kStability)
    throw InputError(models.string(), togt_name + "/, " + togs_name + "/",
                     "a TOG-T and a TOG-S model");
  gripper.check_same(togs->gripper(), (models / togs_name).string());
  return {togt, togs};
}

CategoryScorer tog_scorer(const fs::path& models, const std::string& category,
                          const std::string& task, const grasp::Gripper& gripper,
                          const std::string& togt_name) {
  const TogModels m = load_tog_models(models, gripper, togt_name);
  const auto togt = m.togt, togs = m.togs;
  const int t = togt->task_index(category, task);
  const Scorer score = [togt, togs, t](const geometry::VoxelGrid& grid,
                                       const std::vector<grasp::SurfaceGrasp>& grasps,
                                       std::vector<float>& task, std::vector<float>& stability) {
    // The gripper turned by pi about its approach is the same gripper; the networks see two
    // rolls. TOG-S: the mean of both.
    std::vector<nets::GraspFeatures> g;
    g.reserve(2 * grasps.size());
    for (auto s : grasps) {
      g.push_back(nets::grasp_features(s, grid.frame));
      s.roll += M_PI;
      g.push_back(nets::grasp_features(s, grid.frame));
    }
    const auto both = togs->score(togs->encode(grid), g, -1);
    stability.resize(grasps.size());
    for (std::size_t i = 0; i < grasps.size(); ++i)
      stability[i] = (both[2 * i] + both[2 * i + 1]) / 2;
    // TOG-T learned g from human grasps, whose s is the palm's offset, a few centimetres
    // outside the surface, not a TCP's inside it, and whose roll tells the thumb's side. It
    // judges where and how the gripper closes: each (p, n, omega) at the palm offsets below and
    // both rolls, the best of them (as the regions do).
    const std::vector<double> palm_offsets = {-0.02, 0.0, 0.02};
    const std::size_t per = 2 * palm_offsets.size();
    std::map<std::array<double, 7>, std::size_t> unique;
    std::vector<std::size_t> of(grasps.size());
    std::vector<nets::GraspFeatures> h;
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      const auto& s = grasps[i];
      const std::array<double, 7> key = {s.point.x(),  s.point.y(),  s.point.z(), s.normal.x(),
                                         s.normal.y(), s.normal.z(), s.roll};
      const auto [it, fresh] = unique.emplace(key, unique.size());
      of[i] = it->second;
      if (!fresh) continue;
      grasp::SurfaceGrasp palm = s;
      for (const double turn : {0.0, M_PI})
        for (const double o : palm_offsets) {
          palm.roll = s.roll + turn, palm.offset = o;
          h.push_back(nets::grasp_features(palm, grid.frame));
        }
    }
    const auto p = togt->score(togt->encode(grid), h, t);
    task.resize(grasps.size());
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      const auto first = p.begin() + static_cast<std::ptrdiff_t>(of[i] * per);
      task[i] = *std::max_element(first, first + static_cast<std::ptrdiff_t>(per));
    }
  };
  return {score, togs->positive_weight()};
}

namespace {

// The height above the table (camera frame, n.x + d) of the lowest corner of `boxes` at T.
double lowest_corner(const Eigen::Vector4d& table, const geometry::Pose& T_camera_gripper,
                     const std::vector<grasp::Gripper::Box>& boxes) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& b : boxes)
    for (int c = 0; c < 8; ++c)
      lowest = std::min(lowest, table.head<3>().dot(T_camera_gripper * b.corner(c)) + table[3]);
  return lowest;
}

// A part thinner than the pads lying on the table (an 8 mm handle): every fixed offset puts the
// fingertips through the table, and a tilted approach squeezes a round section out from above.
// So each (point, roll) whose normal rises from the table also gets a grasp approaching along
// the table's normal, at the offset that lowers the open gripper's lowest corner to the
// clearance plus kMargin, when all fixed offsets go lower and the fingertips still reach
// kPadReach past the point.
void add_table_offsets(const Segmentation& seg, const grasp::Gripper& gripper,
                       const std::vector<grasp::Gripper::Box>& boxes, const CandidateOptions& opt,
                       Selection& s) {
  constexpr double kPadReach = 0.002, kMargin = 0.0002, kMinRise = 0.5;  // rise: cos 60 deg
  const double highest = *std::max_element(opt.offsets.begin(), opt.offsets.end());
  const double deepest = gripper.pad_depth / 2 - kPadReach;
  const Vector3d up_object = seg.T_camera_object.linear().transpose() * seg.table.head<3>();
  const std::size_t n = s.candidates.size();
  for (std::size_t k = 0; k < n; ++k) {
    grasp::SurfaceGrasp g = s.candidates[k];
    if (g.offset != highest || up_object.dot(g.normal) < kMinRise) continue;  // one per roll
    g.normal = up_object;
    const double lowest =
        lowest_corner(seg.table, seg.T_camera_object * grasp::gripper_pose(g), boxes);
    const double offset = g.offset + opt.clearance + kMargin - lowest;
    if (offset <= highest || offset > deepest) continue;
    g.offset = offset;
    s.candidates.push_back(g);
    s.candidate_point.push_back(s.candidate_point[k]);
  }
}

}  // namespace

std::vector<std::pair<std::string, int>> Selection::Counts::named() const {
  return {{"candidates", candidates},
          {"unstable", unstable},
          {"unsuitable", unsuitable},
          {"collision", collision},
          {"outside_cone", outside_cone},
          {"outside_workspace", outside_workspace},
          {"no_ik", no_ik},
          {"valid", valid}};
}

Selection select_grasps(const View& view, const Segmentation& seg, const CategoryScorer& scorer,
                        const grasp::Gripper& gripper, const RobotConfig& robot, const ArmIk* ik,
                        const CandidateOptions& opt) {
  const double stability_weight =
      opt.stability_weight != 0 ? opt.stability_weight : scorer.stability_weight;
  if (!(stability_weight >= 1))
    throw InputError("--stability-weight", std::to_string(stability_weight),
                     "1 or more (0: the TOG-S's own)");
  Selection s;
  core::LapTimer timer(s.seconds);
  s.object = object_grid(seg);
  timer.lap("grid");

  // Candidates: drawn points x rolls x offsets.
  core::Rng rng(opt.seed);
  const int n = static_cast<int>(s.object.points.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  rng.shuffle(order);
  order.resize(static_cast<std::size_t>(std::min(n, opt.points)));
  for (const int i : order)
    for (int r = 0; r < opt.rolls; ++r)
      for (const double off : opt.offsets) {
        grasp::SurfaceGrasp g;
        g.point = s.object.points[i];
        g.normal = s.object.normals[i];
        // Half a turn: the gripper is the same turned by pi about its approach.
        g.roll = grasp::candidate_roll(r, opt.rolls);
        g.offset = off;
        s.candidates.push_back(g);
        s.candidate_point.push_back(i);
      }
  const auto boxes = gripper.boxes(gripper.max_opening);
  if (seg.has_table && opt.table_offsets) add_table_offsets(seg, gripper, boxes, opt, s);
  s.counts.candidates = static_cast<int>(s.candidates.size());
  timer.lap("candidates");
  scorer.scorer(s.object.grid, s.candidates, s.task, s.stability);
  if (s.task.size() != s.candidates.size() || s.stability.size() != s.candidates.size())
    throw core::Error("grasp scorer: one task and one stability score per candidate expected");
  timer.lap("scoring");

  // The scene the open gripper must miss: every point off the table near the object.
  Eigen::AlignedBox3d near;
  for (const auto& p : seg.points) near.extend(p);
  near.min().array() -= 0.15, near.max().array() += 0.15;
  std::vector<Vector3d> scene;
  for (int r = 0; r < view.points.rows; r += 2)
    for (int c = 0; c < view.points.cols; c += 2) {
      const auto& q = view.points.at<cv::Vec3f>(r, c);
      const Vector3d p(q[0], q[1], q[2]);
      if (!p.allFinite() || !near.contains(p)) continue;
      if (seg.has_table && seg.table.head<3>().dot(p) + seg.table[3] < opt.table_points) continue;
      scene.push_back(p);
    }
  const double cos_cone = std::cos(robot.approach_cone_deg * M_PI / 180);

  enum Verdict : int { kUnstable, kUnsuitable, kCollision, kCone, kWorkspace, kIk, kValid };
  std::vector<int> verdict(s.candidates.size());
  std::vector<RankedGrasp> ranked(s.candidates.size());
  const auto judge = [&](std::size_t i, double min_stability) {
    auto& v = verdict[i];
    if (s.stability[i] < min_stability) return void(v = kUnstable);
    if (s.task[i] < opt.min_task) return void(v = kUnsuitable);
    RankedGrasp& g = ranked[i];
    g.g = s.candidates[i];
    g.T_object_gripper = grasp::gripper_pose(g.g);
    g.T_camera_gripper = seg.T_camera_object * g.T_object_gripper;
    const geometry::Pose T_gripper_camera = g.T_camera_gripper.inverse();
    // The table: no corner of the open gripper below the clearance.
    if (seg.has_table && lowest_corner(seg.table, g.T_camera_gripper, boxes) < opt.clearance)
      return void(v = kCollision);
    double reach = 0;
    for (const auto& p : scene) {
      const Vector3d q = T_gripper_camera * p;
      for (const auto& b : boxes)
        if (((q - b.centre).cwiseAbs().array() <= b.half.array()).all())
          return void(v = kCollision);
      // Points between the pads set the closing width.
      if (std::abs(q.y()) <= gripper.finger_width / 2 && q.z() <= gripper.pad_depth / 2 &&
          q.z() >= -gripper.pad_depth / 2 && std::abs(q.x()) < gripper.max_opening / 2)
        reach = std::max(reach, std::abs(q.x()));
    }
    g.opening = std::min(gripper.max_opening, 2 * reach + 0.01);
    g.T_base_gripper = robot.T_base_camera * g.T_camera_gripper;
    if (g.T_base_gripper.linear().col(2).dot(robot.approach_axis) < cos_cone)
      return void(v = kCone);
    if (!robot.workspace.contains(g.T_base_gripper.translation())) return void(v = kWorkspace);
    g.task = s.task[i], g.stability = s.stability[i];
    g.score =
        opt.gate ? g.stability : g.task * nets::prior_corrected(g.stability, stability_weight);
    v = kValid;
  };
  const auto valid_ones = [&] {
    std::vector<std::size_t> valid;
    for (std::size_t i = 0; i < verdict.size(); ++i)
      if (verdict[i] == kValid) valid.push_back(i);
    return valid;
  };
  core::parallel_for(s.candidates.size(), [&](std::size_t i) { judge(i, opt.min_stability); });
  for (const int v : verdict) {
    int* counts[] = {&s.counts.unstable, &s.counts.unsuitable, &s.counts.collision,
                     &s.counts.outside_cone, &s.counts.outside_workspace};
    if (v < kIk) ++*counts[v];
  }
  auto valid = valid_ones();
  if (valid.empty() && opt.fallback) {
    // The fallback: TOG-S's threshold dropped, so that the task-suitable grasp TOG-S doubts
    // least still beats none. The counts stay those of the paper's rule.
    core::parallel_for(s.candidates.size(), [&](std::size_t i) {
      if (verdict[i] == kUnstable) judge(i, 0);
    });
    valid = valid_ones();
    s.fallback = !valid.empty();
  }
  timer.lap("collision+reach");

  std::sort(valid.begin(), valid.end(), [&](std::size_t a, std::size_t b) {
    return ranked[a].score != ranked[b].score ? ranked[a].score > ranked[b].score : a < b;
  });
  // Inverse kinematics last, in rank order until top_k pass: it is the slowest test.
  for (const std::size_t i : valid) {
    if (static_cast<int>(s.top.size()) == opt.top_k) break;
    auto& g = ranked[i];
    if (ik && !ik->solve(g.T_base_gripper * robot.T_tip_tcp.inverse(), &g.joints)) {
      s.counts.no_ik += !s.fallback;
      continue;
    }
    s.top.push_back(g);
  }
  s.counts.valid = s.fallback ? 0 : static_cast<int>(valid.size()) - s.counts.no_ik;
  timer.lap("ranking+ik");
  return s;
}

}  // namespace tograsp::robot
