#pragma once
// Binary occupancy grids (default 50^3), the object representation M_V of the paper.
//
// Fitting (the paper: "scaling the points to fit inside a 50 x 50 x 50 grid"): the grid is a
// cube whose centre is the centre of the shape's axis-aligned bounding box; the longest box
// side spans n - 2*pad voxels (aspect kept), so `pad` empty layers surround the shape.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

struct GridFrame {
  int n = 50;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // corner of voxel (0,0,0), metres
  double voxel_size = 0;                             // edge length, metres
};

// Throws InputError if the box is empty or flat in all directions, n < 1 or pad too large.
GridFrame fit_frame(const Eigen::AlignedBox3d& box, int n = 50, int pad = 1);

struct VoxelGrid {
  GridFrame frame;
  std::vector<std::uint8_t> occupancy;  // n^3 entries, index (x * n + y) * n + z, 0 or 1

  explicit VoxelGrid(const GridFrame& f = {});
  int n() const { return frame.n; }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(x) * frame.n + y) * frame.n + z;
  }
  bool at(int x, int y, int z) const { return occupancy[index(x, y, z)] != 0; }
  Eigen::Vector3d center(int x, int y, int z) const;
  std::size_t count() const;
};

// Voxels touched by the surface (exact triangle/box overlap test).
VoxelGrid voxelize_surface(const Mesh& mesh, const GridFrame& frame);
// The surface plus every voxel not reachable from the grid border through empty voxels
// (6-connected flood fill), i.e. the solid for any mesh closed at the grid's resolution.
VoxelGrid voxelize_solid(const Mesh& mesh, const GridFrame& frame);
// Voxels containing at least one point; points outside the frame are ignored.
VoxelGrid voxelize_points(const std::vector<Eigen::Vector3d>& points, const GridFrame& frame);

// F1 = 2|A and B| / (|A| + |B|) (paper Sec. V-A1); 1 when both are empty. Throws InputError
// if the resolutions differ.
double f1_score(const VoxelGrid& a, const VoxelGrid& b);
// f1_score of every pair of `grids` (row-major M x M, 1 on the diagonal), 64 voxels a word:
// the pairs of a retrieval library at load, rows on core::parallel_for. Throws InputError if
// the resolutions differ.
std::vector<double> pairwise_f1(const std::vector<VoxelGrid>& grids);

// The largest binvox grid side read (docs/formats.md, "Limits"): 512^3 voxels, 128 MiB.
inline constexpr int kMaxBinvoxSide = 512;

// binvox files (ShapeNet's voxel format: run-length bytes, y fastest, then z, then x;
// translate = origin, scale = n * voxel_size). Save is atomic; load throws InputError naming
// the file and the bad header field or a short data section.
void save_binvox(const VoxelGrid& grid, const std::filesystem::path& file);
VoxelGrid load_binvox(const std::filesystem::path& file);

}  // namespace tograsp::geometry
