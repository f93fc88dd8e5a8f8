#include "tograsp/robot/arm.hpp"

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <cmath>

#include "tograsp/core/config.hpp"
#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/rng.hpp"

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

}  // namespace tograsp::robot
