#pragma once
// What lies between a parallel-jaw gripper's fingers, at the millimetre, in the grasp's own
// frame: the input of TOG-S's fine branch (docs/tog.md), as GPD's grasp images are. The box is
// the closing region and a margin around it, in the gripper frame (x closing, y along the pads,
// z the approach, origin the TCP): x across both open fingers, y the pads' width and a margin
// either side, z from behind the palm's face to a margin past the fingertips. The points in it
// are projected along each of its three axes onto a grid of `pitch` cells, three channels each:
// whether a point falls in the cell, how deep the nearest one lies along the projection (0 at the
// box's near face, 1 at its far one; the near face is the fingertips' along z, the -x and -y
// faces along x and y), and how much that point's surface faces the closing axis (|n . x|, the
// antipodal cue).
#include <Eigen/Core>
#include <vector>

#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/gripper.hpp"

namespace tograsp::grasp {

struct ClosingRegion {
  Eigen::Vector3d min, max;  // the box, gripper frame, m
  double pitch = 0.002;      // m per cell
  Eigen::Vector3i cells;     // along x, y, z
  // Floats of the input: the three projections, each 3 channels of its two axes' cells (along z:
  // x by y; along y: x by z; along x: y by z), row-major, the first axis slowest.
  int size() const;
};

// The region of `gripper` at `pitch` (m, > 0) with `margin` (m, >= 0) beyond the pads' width
// and the fingertips. Throws InputError for a pitch that is not positive, a negative margin or
// a region of more than 100 000 cells in a projection.
ClosingRegion closing_region(const Gripper& gripper, double pitch = 0.002, double margin = 0.01);

// The input of one grasp: `points` and their unit `normals` (any frame F) seen by the gripper at
// T_F_gripper, rasterised into region.size() floats at `out`. Points outside the box are left out.
void closing_region_input(const ClosingRegion& region, const std::vector<Eigen::Vector3d>& points,
                          const std::vector<Eigen::Vector3d>& normals,
                          const geometry::Pose& T_F_gripper, float* out);

}  // namespace tograsp::grasp
