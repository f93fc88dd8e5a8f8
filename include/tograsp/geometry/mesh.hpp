#pragma once
// Triangle meshes in metres, faces counter-clockwise seen from outside, with optional
// per-face part labels (an index into part_names).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace tograsp::geometry {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> face_parts;  // empty (unlabelled) or one entry per face
  std::vector<std::string> part_names;

  bool has_parts() const { return !face_parts.empty(); }
};

// Throws InputError naming `where` on: no faces, non-finite vertex, face index out of range,
// zero-area face, part label count or index out of range.
void validate(const Mesh& mesh, const std::string& where);

// Removes faces whose area is below 1e-12 of the squared bounding-box diagonal, and the
// vertices no face uses. Returns the number of faces removed.
std::size_t remove_degenerate_faces(Mesh& mesh);

Eigen::AlignedBox3d bounds(const Mesh& mesh);
double face_area(const Mesh& mesh, std::size_t f);
Eigen::Vector3d face_normal(const Mesh& mesh, std::size_t f);  // unit, outward for CCW
double surface_area(const Mesh& mesh);
// Enclosed volume by the divergence theorem (m^3); meaningful for watertight meshes.
double volume(const Mesh& mesh);
// Every undirected edge is used by exactly two faces, in opposite directions.
bool is_watertight(const Mesh& mesh);

// Applies `t` to every vertex (a reflection also flips the face winding).
void transform(Mesh& mesh, const Eigen::Affine3d& t);

}  // namespace tograsp::geometry
