#pragma once
// Grasp quality in the wrench space: force closure, the Ferrari-Canny epsilon (the radius of
// the largest ball around the origin inside the convex hull of the contact wrenches, L1 over
// contacts) and the hull's volume (GraspIt's "volume" quality). Hull by Qhull.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace tograsp::grasp {

struct Contact {
  Eigen::Vector3d point;   // on the object surface, object frame (m)
  Eigen::Vector3d normal;  // outward surface normal, unit
  int link = -1;           // hand link touching it (hand::link_names)
  int part = -1;           // object part (category parts), -1 if unlabelled
};

struct Quality {
  bool force_closure = false;
  double epsilon = 0;  // 0 without force closure
  double volume = 0;   // 6-D volume of the wrench hull
};

// Each contact pushes along -normal with friction `mu`, its cone approximated by `edges`
// unit-normal-force edges. Finger pads are soft: `torsion` (m) adds the torsional friction of a
// contact patch, two wrenches of a unit normal force with a moment of +-mu * torsion about
// the normal (0 gives hard point contacts, with which two antipodal fingers can never resist a
// twist about the line joining them). Torques are taken about `centre` and divided by
// `torque_scale` (m, e.g. the object's radius) so that forces and torques are comparable; both
// make epsilon independent of where the object is. Degenerate hulls (too few or coplanar
// wrenches) give no force closure.
Quality grasp_quality(const std::vector<Contact>& contacts, const Eigen::Vector3d& centre,
                      double torque_scale, double mu = 0.5, int edges = 8, double torsion = 0.005);

}  // namespace tograsp::grasp
