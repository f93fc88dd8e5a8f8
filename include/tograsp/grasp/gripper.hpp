#pragma once
// The parallel-jaw gripper (configs/gripper.yaml) and the map between g = (n, omega, s) and its
// pose (docs/grasps.md). Gripper frame: z the approach, x the closing direction, origin the tool
// centre point (TCP) between the fingertip pads. g places the TCP at p + s n with z = -n and x
// at roll omega from roll_reference(n): s < 0 puts the TCP inside the surface, the fingers then
// closing across the object.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tograsp/core/config.hpp"
#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/representation.hpp"

namespace tograsp::grasp {

// The gripper candidates the robot side draws at each surface point, and the ones TOG-S is
// labelled on, so that it learns where it will be asked: TCP offsets s along n inside the
// surface (metres), fine near it, where objects lying on a table must be held; rolls over half
// a turn from -90 degrees (the gripper is the same turned by pi about its approach).
inline const std::vector<double> kCandidateOffsets = {-0.025, -0.015, -0.008, -0.003};
inline constexpr int kCandidateRolls = 8;
// The r-th of `rolls` candidate rolls over half a turn from -90 degrees (radians).
inline double candidate_roll(int r, int rolls) {
  return -M_PI / 2 + M_PI * r / rolls;
}

struct Gripper {
  std::string name = "franka-hand";  // lower-case letters, digits and '-'
  double max_opening = 0.08, finger_length = 0.045, finger_width = 0.02, finger_thickness = 0.01;
  double pad_depth = 0.015;
  Eigen::Vector3d palm = Eigen::Vector3d(0.06, 0.2, 0.05);
  double max_force = 70;

  // Throws InputError naming the file and key for a missing, unknown or non-positive value.
  static Gripper from_config(const core::Config& config);
  static Gripper builtin();  // configs/gripper.yaml: the Franka Hand
  // A gripper YAML (configs/gripper*.yaml), or the builtin for an empty path. Throws as
  // from_config, or InputError for a missing file.
  static Gripper load(const std::filesystem::path& file);
  nlohmann::json to_json() const;  // every field, as recorded by labels and TOG-S checkpoints
  // `base` for the builtin gripper's name, else base + "-" + name: where its stability labels
  // (<lib>/stability) and its TOG-S (<models>/togs) live.
  std::string folder(const std::string& base) const;
  // Throws InputError naming `where` unless `recorded` (a TOG-S checkpoint's or a label set's
  // gripper; null: made before grippers were recorded, i.e. the builtin) is this gripper.
  void check_same(const nlohmann::json& recorded, const std::string& where) const;
  // The same for a folder of stability labels: its gripper.json, or the builtin when it has
  // labels but no such file; a missing or empty folder passes.
  void check_labels(const std::filesystem::path& dir) const;

  // Collision boxes in the gripper frame at an opening (metres between the pads): the palm and
  // the two fingers. Each box: centre and half extents, axis-aligned in the gripper frame.
  struct Box {
    Eigen::Vector3d centre, half;
    // Corner k in [0, 8): bit 0 picks +x, bit 1 +y, bit 2 +z.
    Eigen::Vector3d corner(int k) const {
      return centre + Eigen::Vector3d(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(),
                                      k & 4 ? half.z() : -half.z());
    }
  };
  std::vector<Box> boxes(double opening) const;
};

// T_object_gripper of g. Throws InputError for a normal that is not unit.
geometry::Pose gripper_pose(const SurfaceGrasp& g);
// g of a gripper pose on `mesh` (object frame): p is where the approach axis, from behind the
// gripper, first meets the surface, n is that face's normal turned outward against the approach,
// omega the roll of the gripper's x axis, s the TCP's offset along n. Throws InputError when
// the approach axis misses the mesh.
SurfaceGrasp grasp_of_gripper(const geometry::Pose& T_object_gripper, const geometry::Mesh& mesh);

}  // namespace tograsp::grasp
