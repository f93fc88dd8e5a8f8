#pragma once
// Closed primitive meshes.
#include <Eigen/Core>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

// A watertight capsule around segment a-b with radius r (a sphere when a == b), outward faces,
// `segments` points around and `rings` rings per hemisphere. Throws InputError if r <= 0.
Mesh capsule_mesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, int segments = 16,
                  int rings = 6);

}  // namespace tograsp::geometry
