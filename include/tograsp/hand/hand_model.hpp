#pragma once
// A kinematic right human hand: 21 joint angles beta (paper Sec. III-A) and a wrist pose.
//
// Hand frame (paper Fig. 4): origin at the wrist; x from the wrist towards the middle finger's
// MCP joint; z the palm normal, pointing out of the palm (the approach direction that becomes
// the grasp normal n); y = z x x, so the thumb lies on the -y side. Positive flexion curls a
// finger towards +z. Units: metres, radians. Every DOF and limit is listed in docs/hand.md.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::hand {

inline constexpr int kJoints = 21;
inline constexpr int kKeypoints = 21;
inline constexpr int kLinks = 16;  // palm, then three segments per finger (thumb first)
using Beta = Eigen::Matrix<double, kJoints, 1>;
using Keypoints = std::array<Eigen::Vector3d, kKeypoints>;

enum Finger { kThumb = 0, kIndex, kMiddle, kRing, kPinky };

struct Joint {
  std::string name;     // e.g. "index_mcp_flex"
  double lower, upper;  // radians
};

// beta layout: thumb cmc_flex, cmc_abd, cmc_rot, mcp_flex, ip_flex (0-4); then for index,
// middle, ring, pinky: mcp_flex, mcp_abd, pip_flex, dip_flex (5-8, 9-12, 13-16, 17-20).
const std::array<Joint, kJoints>& joints();
// Keypoint names in FHB order: wrist; thumb, index, middle, ring, pinky MCP; then PIP, DIP,
// TIP of each finger in that order (for the thumb: CMC, MCP, IP, tip).
const std::array<std::string, kKeypoints>& keypoint_names();
// Link names: palm, thumb_metacarpal, thumb_proximal, thumb_distal, index_proximal, ...
const std::array<std::string, kLinks>& link_names();

struct Capsule {
  Eigen::Vector3d a, b;  // segment ends, hand frame
  double radius;
  int link;
};

// A virtual contact (GraspIt's term): a point on the palmar skin where the hand is meant to
// touch, with its outward normal.
struct Pad {
  Eigen::Vector3d point, normal;  // hand frame
  int link;
};

// The posed hand's collision capsules and virtual contacts, from one forward-kinematics pass.
struct HandGeometry {
  std::vector<Capsule> capsules;  // palm capsules, then one per finger segment (thumb first)
  std::vector<Pad> pads;          // three on the palm, then one per finger segment
};

class HandModel {
 public:
  // Wrist crease to middle fingertip, metres; every length scales with it. Throws InputError
  // outside [0.15, 0.23].
  explicit HandModel(double hand_length = 0.19);
  double hand_length() const { return length_; }

  // Segment lengths (m) per finger: proximal, middle, distal (thumb: metacarpal, proximal,
  // distal), and the base (MCP / thumb CMC) positions in the hand frame.
  const std::array<std::array<double, 3>, 5>& segment_lengths() const { return segments_; }
  const std::array<Eigen::Vector3d, 5>& bases() const { return bases_; }
  const std::array<Eigen::Matrix3d, 5>& base_rotations() const { return base_rot_; }

  // The 21 keypoints in the hand frame (scaled by `scale` about the wrist).
  Keypoints keypoints(const Beta& beta, double scale = 1.0) const;
  // Collision geometry (palm capsules, then one per finger segment) and virtual contacts (three
  // on the palm, then one on the palmar side of every finger segment, at its middle; at 60 % of
  // the distal segments), in the hand frame.
  HandGeometry pose(const Beta& beta) const;
  // A skin for rendering: one closed capsule mesh per collision capsule (so every component
  // is watertight), in the hand frame; vertex_links[i] is the link of vertex i.
  geometry::Mesh skin(const Beta& beta, std::vector<int>* vertex_links = nullptr) const;

  // beta clamped to the joint limits.
  static Beta clamp(const Beta& beta);
  // Throws InputError naming `where` if beta has a non-finite entry or violates a limit.
  static void check(const Beta& beta, const std::string& where);

 private:
  double length_;
  std::array<std::array<double, 3>, 5> segments_;
  std::array<Eigen::Vector3d, 5> bases_;
  std::array<Eigen::Matrix3d, 5> base_rot_;
};

}  // namespace tograsp::hand
