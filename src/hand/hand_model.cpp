#include "tograsp/hand/hand_model.hpp"

#include <cmath>

#include "kinematics.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/shapes.hpp"

namespace tograsp::hand {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kReferenceLength = 0.19;  // the hand the numbers below describe

Joint joint(const std::string& name, double lo_deg, double hi_deg) {
  return {name, lo_deg * kDeg, hi_deg * kDeg};
}

Matrix3d frame_from(const Vector3d& x, const Vector3d& z_hint) {
  Matrix3d r;
  r.col(0) = x.normalized();
  r.col(2) = (z_hint - z_hint.dot(r.col(0)) * r.col(0)).normalized();
  r.col(1) = r.col(2).cross(r.col(0));
  return r;
}
}  // namespace

const std::array<Joint, kJoints>& joints() {
  static const std::array<Joint, kJoints> j = {
      joint("thumb_cmc_flex", -15, 60), joint("thumb_cmc_abd", -20, 50),
      joint("thumb_cmc_rot", -35, 35),  joint("thumb_mcp_flex", -10, 60),
      joint("thumb_ip_flex", -15, 85),  joint("index_mcp_flex", -20, 90),
      joint("index_mcp_abd", -20, 20),  joint("index_pip_flex", 0, 110),
      joint("index_dip_flex", 0, 85),   joint("middle_mcp_flex", -20, 90),
      joint("middle_mcp_abd", -15, 15), joint("middle_pip_flex", 0, 110),
      joint("middle_dip_flex", 0, 85),  joint("ring_mcp_flex", -20, 90),
      joint("ring_mcp_abd", -20, 20),   joint("ring_pip_flex", 0, 110),
      joint("ring_dip_flex", 0, 85),    joint("pinky_mcp_flex", -20, 90),
      joint("pinky_mcp_abd", -25, 25),  joint("pinky_pip_flex", 0, 110),
      joint("pinky_dip_flex", 0, 85)};
  return j;
}

const std::array<std::string, kKeypoints>& keypoint_names() {
  static const std::array<std::string, kKeypoints> n = {
      "wrist",      "thumb_mcp", "index_mcp", "middle_mcp", "ring_mcp",  "pinky_mcp",  "thumb_pip",
      "thumb_dip",  "thumb_tip", "index_pip", "index_dip",  "index_tip", "middle_pip", "middle_dip",
      "middle_tip", "ring_pip",  "ring_dip",  "ring_tip",   "pinky_pip", "pinky_dip",  "pinky_tip"};
  return n;
}

const std::array<std::string, kLinks>& link_names() {
  // Filled from literals: GCC's -fsanitize=thread build warned (-Wmaybe-uninitialized) on the
  // unwinding path of a braced array of 16 strings.
  static const std::array<std::string, kLinks> n = [] {
    constexpr std::array<const char*, kLinks> names = {
        "palm",           "thumb_metacarpal", "thumb_proximal", "thumb_distal",
        "index_proximal", "index_middle",     "index_distal",   "middle_proximal",
        "middle_middle",  "middle_distal",    "ring_proximal",  "ring_middle",
        "ring_distal",    "pinky_proximal",   "pinky_middle",   "pinky_distal"};
    std::array<std::string, kLinks> a;
    for (int i = 0; i < kLinks; ++i) a[i] = names[i];
    return a;
  }();
  return n;
}

HandModel::HandModel(double hand_length) : length_(hand_length) {
  if (!(hand_length >= 0.15 && hand_length <= 0.23)) {
    throw core::InputError("hand", "hand length " + std::to_string(hand_length) + " m",
                           "a length in [0.15, 0.23] m (wrist crease to middle fingertip)");
  }
  const double s = hand_length / kReferenceLength;
  // Adult segment lengths and joint centres for a 19 cm hand (docs/hand.md), scaled.
  segments_ = {{{0.046, 0.032, 0.028},
                {0.042, 0.025, 0.022},
                {0.046, 0.028, 0.022},
                {0.043, 0.027, 0.022},
                {0.034, 0.020, 0.020}}};
  for (auto& f : segments_) {
    for (double& l : f) l *= s;
  }
  bases_ = {Vector3d(0.027, -0.019, 0.008), Vector3d(0.090, -0.022, 0), Vector3d(0.094, 0, 0),
            Vector3d(0.087, 0.019, 0), Vector3d(0.078, 0.036, 0)};
  for (auto& b : bases_) b *= s;
  // The thumb's metacarpal points distally and radially, tilted towards the palm; it flexes
  // across the palm (its local z) towards the fingers.
  const double a = 40 * kDeg, tilt = 25 * kDeg;
  base_rot_[kThumb] = frame_from(
      Vector3d(std::cos(a) * std::cos(tilt), -std::sin(a) * std::cos(tilt), std::sin(tilt)),
      Vector3d(0.25, 0.6, 0.75));
  const double splay[5] = {0, -0.10, 0.0, 0.08, 0.17};
  for (int f = 1; f < 5; ++f) base_rot_[f] = detail::rot<double>(2, splay[f]);
}

Keypoints HandModel::keypoints(const Beta& beta, double scale) const {
  Keypoints kp;
  detail::keypoints<double>(*this, beta.data(), scale, kp.data());
  return kp;
}

HandGeometry HandModel::pose(const Beta& beta) const {
  const double s = length_ / kReferenceLength;
  std::array<std::array<Vector3d, 4>, 5> chain;
  std::array<std::array<Matrix3d, 3>, 5> frames;
  detail::finger_chain<double>(*this, beta.data(), 1.0, chain, &frames);
  HandGeometry out;
  // Palm: a capsule from near the wrist to each finger's MCP, one across the MCP row and one
  // across the wrist. Its palmar surface lies at about z = +12 mm.
  for (int f = 1; f < 5; ++f) {
    out.capsules.push_back({Vector3d(0.022 * s, 0.5 * bases_[f].y(), 0),
                            bases_[f] - 0.006 * s * Vector3d::UnitX(), 0.0125 * s, 0});
  }
  out.capsules.push_back({bases_[kIndex], bases_[kPinky], 0.011 * s, 0});
  out.capsules.push_back(
      {Vector3d(0.014 * s, -0.018 * s, 0), Vector3d(0.014 * s, 0.026 * s, 0), 0.014 * s, 0});
  for (const Vector3d& p :
       {Vector3d(0.045, -0.008, 0), Vector3d(0.072, 0.002, 0), Vector3d(0.06, 0.024, 0)}) {
    out.pads.push_back({p * s + Vector3d(0, 0, 0.0125 * s), Vector3d::UnitZ(), 0});
  }
  const double radius[5][3] = {{0.0115, 0.0095, 0.0085},
                               {0.0095, 0.0085, 0.0075},
                               {0.0098, 0.0088, 0.0078},
                               {0.0092, 0.0083, 0.0073},
                               {0.0082, 0.0073, 0.0065}};
  for (int f = 0; f < 5; ++f) {
    for (int k = 0; k < 3; ++k) {
      const Capsule c{chain[f][k], chain[f][k + 1], radius[f][k] * s, 1 + 3 * f + k};
      const Vector3d n = frames[f][k].col(2);
      const double t = k == 2 ? 0.6 : 0.5;
      out.capsules.push_back(c);
      out.pads.push_back({c.a + t * (c.b - c.a) + c.radius * n, n, c.link});
    }
  }
  return out;
}

geometry::Mesh HandModel::skin(const Beta& beta, std::vector<int>* vertex_links) const {
  geometry::Mesh mesh;
  if (vertex_links) vertex_links->clear();
  for (const Capsule& c : pose(beta).capsules) {
    const geometry::Mesh part = geometry::capsule_mesh(c.a, c.b, c.radius, 18, 6);
    const int offset = static_cast<int>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const auto& f : part.faces) mesh.faces.push_back(f.array() + offset);
    if (vertex_links) vertex_links->insert(vertex_links->end(), part.vertices.size(), c.link);
  }
  return mesh;
}

Beta HandModel::clamp(const Beta& beta) {
  Beta out;
  for (int i = 0; i < kJoints; ++i) {
    out[i] = std::min(std::max(beta[i], joints()[i].lower), joints()[i].upper);
  }
  return out;
}

void HandModel::check(const Beta& beta, const std::string& where) {
  for (int i = 0; i < kJoints; ++i) {
    const auto& j = joints()[i];
    if (!std::isfinite(beta[i]) || beta[i] < j.lower - 1e-9 || beta[i] > j.upper + 1e-9) {
      throw core::InputError(where, j.name + " = " + std::to_string(beta[i] / kDeg) + " deg",
                             "a finite angle in [" + std::to_string(j.lower / kDeg) + ", " +
                                 std::to_string(j.upper / kDeg) + "] deg");
    }
  }
}

}  // namespace tograsp::hand
