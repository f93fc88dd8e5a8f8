#include "tograsp/grasp/representation.hpp"

#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/distance_field.hpp"

namespace tograsp::grasp {

using Eigen::Vector3d;

Vector3d roll_reference(const Vector3d& n) {
  const Vector3d axis = std::abs(n.dot(Vector3d::UnitZ())) > std::cos(25 * M_PI / 180)
                            ? Vector3d::UnitX()
                            : Vector3d::UnitZ();
  return (axis - axis.dot(n) * n).normalized();
}

double roll_of(const Vector3d& n, const Vector3d& x_axis) {
  const Vector3d r = roll_reference(n), approach = -n;
  const Vector3d x = x_axis - x_axis.dot(n) * n;
  return std::atan2(approach.dot(r.cross(x)), r.dot(x));
}

Vector3d palm_centre(const hand::HandModel& hand) {
  const auto pads = hand.pose(hand::Beta::Zero()).pads;
  return (pads[0].point + pads[1].point + pads[2].point) / 3;
}

SurfaceGrasp surface_grasp(const hand::HandModel& hand, const geometry::Mesh& mesh,
                           const geometry::Pose& T) {
  if (mesh.faces.empty()) throw core::InputError("surface grasp", "mesh", "at least one face");
  const Vector3d c = T * palm_centre(hand);
  std::size_t face = 0;
  SurfaceGrasp g;
  g.point = geometry::nearest_surface_point(mesh, c, &face);
  g.normal = geometry::face_normal(mesh, face);
  g.offset = (c - g.point).dot(g.normal);
  g.roll = roll_of(g.normal, T.linear().col(0));
  return g;
}

geometry::Pose hand_pose(const hand::HandModel& hand, const SurfaceGrasp& g) {
  const Vector3d z = -g.normal.normalized();
  const Vector3d r = roll_reference(g.normal.normalized());
  // r turned by omega about the approach z (Rodrigues; r is normal to z).
  const Vector3d x = std::cos(g.roll) * r + std::sin(g.roll) * z.cross(r);
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  const Vector3d centre = g.point + g.offset * g.normal.normalized();
  return geometry::make_pose(R, centre - R * palm_centre(hand));
}

nlohmann::json to_json(const SurfaceGrasp& g) {
  return {{"point", {g.point.x(), g.point.y(), g.point.z()}},
          {"normal", {g.normal.x(), g.normal.y(), g.normal.z()}},
          {"roll", g.roll},
          {"offset", g.offset}};
}

SurfaceGrasp surface_grasp_from_json(const nlohmann::json& j, const std::string& where) {
  try {
    SurfaceGrasp g;
    for (int k = 0; k < 3; ++k) {
      g.point[k] = j.at("point").at(k).get<double>();
      g.normal[k] = j.at("normal").at(k).get<double>();
    }
    g.roll = j.at("roll").get<double>();
    g.offset = j.at("offset").get<double>();
    if (!(std::abs(g.normal.norm() - 1) < 1e-3))
      throw core::InputError(where, "normal", "a unit vector");
    return g;
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(where, "g",
                           std::string("point, normal, roll, offset (") + e.what() + ")");
  }
}

}  // namespace tograsp::grasp
