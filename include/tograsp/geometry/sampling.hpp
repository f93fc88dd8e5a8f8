#pragma once
#include <Eigen/Core>
#include <vector>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // unit face normals, outward for CCW faces
  std::vector<int> faces;                // the face each point lies on
};

// `count` points uniformly distributed over the surface (faces drawn by area, then uniform
// barycentric coordinates). Throws InputError if the mesh has no area.
SurfaceSamples sample_surface(const Mesh& mesh, std::size_t count, core::Rng& rng);

}  // namespace tograsp::geometry
