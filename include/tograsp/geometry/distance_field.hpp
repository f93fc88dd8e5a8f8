#pragma once
// A signed distance field of a mesh on a regular grid: fast distance, normal and nearest-face
// queries for grasp planning (penetration, virtual-contact energy, part lookup).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

class DistanceField {
 public:
  // Grid nodes every `cell` metres over the mesh's bounding box grown by `margin`; the cell
  // grows if that would exceed `max_nodes`. Distances are exact within two cells of the
  // surface and propagated from nearest surface points beyond; the sign (negative inside)
  // comes from a flood fill of the outside and, near the surface, from the nearest face's
  // normal. Throws InputError for an empty mesh or bad sizes.
  explicit DistanceField(const Mesh& mesh, double cell = 0.002, double margin = 0.04,
                         std::size_t max_nodes = 2'000'000);

  // Trilinear signed distance in metres. Outside the grid: the value at the nearest grid point
  // plus the distance to it. With `gradient`, also the gradient of the interpolant (points away
  // from the surface, about unit length).
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  // The face nearest to the grid node nearest to p.
  int nearest_face(const Eigen::Vector3d& p) const;

 private:
  std::size_t node(int x, int y, int z) const {
    return (static_cast<std::size_t>(x) * dims_.y() + y) * dims_.z() + z;
  }
  Eigen::Vector3d origin_;
  double cell_;
  Eigen::Vector3i dims_;
  std::vector<float> dist_;
  std::vector<std::int32_t> face_;
};

// The point of `mesh` nearest to p (exhaustive over faces); `face` receives its face. Throws
// InputError for a mesh without faces.
Eigen::Vector3d nearest_surface_point(const Mesh& mesh, const Eigen::Vector3d& p,
                                      std::size_t* face = nullptr);

// The first face the ray origin + t * direction (t > 0, unit direction) crosses: t, or a
// negative value when it misses; `face` receives the face. Exhaustive (Moller-Trumbore).
double first_hit(const Mesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                 std::size_t* face = nullptr);
// The same over the faces listed in `faces` (indices into mesh.faces) only: for many rays
// that only a known part of the mesh can stop.
double first_hit(const Mesh& mesh, const std::vector<std::size_t>& faces,
                 const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                 std::size_t* face = nullptr);

// Closest point to p on triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace tograsp::geometry
