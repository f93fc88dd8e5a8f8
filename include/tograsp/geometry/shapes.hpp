#pragma once
// Closed primitive meshes.
#include <Eigen/Core>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

// A watertight capsule around segment a-b with radius r (a sphere when a == b), outward faces,
// `segments` points around and `rings` rings per hemisphere. Throws InputError if r <= 0.
Mesh capsule_mesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, int segments = 16,
                  int rings = 6);

// A closed axis-aligned box around `centre` with half extents `half`, outward faces. Throws
// InputError unless every half extent is positive.
Mesh box_mesh(const Eigen::Vector3d& centre, const Eigen::Vector3d& half);

// Appends `part`'s vertices and faces to `into`; the faces take part label `label` (an index
// into into.part_names, which the caller names).
void append(Mesh& into, const Mesh& part, int label);

}  // namespace tograsp::geometry
