#pragma once
// The paper's grasp representation g = (n, omega, s) (Fig. 4), shared by mined human grasps,
// TOG-T / TOG-S and the robot side. n is located: it is the outward surface normal at the
// point p where the approach meets the surface, taken as the surface point nearest the palm
// centre. omega is the roll about the approach direction -n; s the offset of the palm centre
// from p along n (negative if the palm is inside). Object frame, metres, radians.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/hand_model.hpp"

namespace tograsp::grasp {

struct SurfaceGrasp {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // p, on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // n, outward, unit
  double roll = 0;                                    // omega in (-pi, pi]
  double offset = 0;                                  // s
};

// The direction of zero roll in the plane normal to n: the object's z axis projected there, or
// its x axis when n is within 25 degrees of z.
Eigen::Vector3d roll_reference(const Eigen::Vector3d& normal);
// The roll of a hand (or gripper) whose x axis is `x_axis`: the angle from roll_reference(n)
// to x_axis projected on the plane, right-handed about the approach direction -n.
double roll_of(const Eigen::Vector3d& normal, const Eigen::Vector3d& x_axis);

// The palm centre in the hand frame: the mean of the palm's virtual contacts.
Eigen::Vector3d palm_centre(const hand::HandModel& hand);

// g of a hand at T_object_hand on `mesh` (object frame). Throws InputError for an empty mesh.
SurfaceGrasp surface_grasp(const hand::HandModel& hand, const geometry::Mesh& mesh,
                           const geometry::Pose& T_object_hand);
// The hand pose that realises g: z = -n, x at roll omega, palm centre at p + s n.
geometry::Pose hand_pose(const hand::HandModel& hand, const SurfaceGrasp& g);

nlohmann::json to_json(const SurfaceGrasp& g);
// Throws InputError naming `where` for missing or malformed fields.
SurfaceGrasp surface_grasp_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace tograsp::grasp
