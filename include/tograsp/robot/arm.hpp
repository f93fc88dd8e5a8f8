#pragma once
// The robot arm: where it stands relative to the camera, what it can reach, and the inverse
// kinematics of its URDF chain (KDL).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tograsp/geometry/transform.hpp"
#include "tograsp/robot/segment.hpp"

namespace tograsp::robot {

// Where the robot is and what it can reach (configs/robot.yaml). Without a file: the base is
// the camera, grasps approach within 80 degrees of the viewing direction, no workspace limit.
struct RobotConfig {
  geometry::Pose T_base_camera = geometry::Pose::Identity();
  Box workspace{Eigen::Vector3d::Constant(-1e9), Eigen::Vector3d::Constant(1e9)};  // TCP, base
  Eigen::Vector3d approach_axis = Eigen::Vector3d::UnitZ();  // base frame, unit
  double approach_cone_deg = 80;
  std::filesystem::path urdf;  // empty: no inverse kinematics
  std::string base_link, tip_link;
  geometry::Pose T_tip_tcp = geometry::Pose::Identity();

  // Keys T_base_camera (16 numbers, row-major), workspace (6: min then max), approach_axis,
  // approach_cone_deg, urdf (relative to the file), base_link, tip_link, T_tip_tcp. Throws
  // InputError naming the file and key; loads the URDF to check the chain.
  static RobotConfig load(const std::filesystem::path& yaml);
};

// Inverse kinematics of a URDF chain with KDL (kdl_parser, Levenberg-Marquardt from several
// starts, joint limits enforced).
class ArmIk {
 public:
  // Throws InputError naming the file for an unreadable URDF or a missing link / chain.
  ArmIk(const std::filesystem::path& urdf, const std::string& base, const std::string& tip);
  ~ArmIk();
  ArmIk(const ArmIk&) = delete;
  ArmIk& operator=(const ArmIk&) = delete;
  int joints() const;
  // True when some joint vector within the limits puts the tip at T_base_tip (1 mm, 1 degree);
  // fills `q` with it. Thread-safe.
  bool solve(const geometry::Pose& T_base_tip, std::vector<double>* q = nullptr) const;
  geometry::Pose forward(const std::vector<double>& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tograsp::robot
