#include "tograsp/grasp/closing_region.hpp"

#include <algorithm>
#include <cmath>

#include "tograsp/core/error.hpp"

namespace tograsp::grasp {

using Eigen::Vector3d;

namespace {

// The projection along `axis`: its two in-plane axes, the first slowest.
constexpr int kPlane[3][2] = {{1, 2}, {0, 2}, {0, 1}};
// In the order of the input: along z, then y, then x.
constexpr int kAlong[3] = {2, 1, 0};

}  // namespace

int ClosingRegion::size() const {
  int n = 0;
  for (const int a : kAlong) n += 3 * cells[kPlane[a][0]] * cells[kPlane[a][1]];
  return n;
}

ClosingRegion closing_region(const Gripper& g, double pitch, double margin) {
  if (!(pitch > 0)) throw core::InputError("closing region", "pitch", "a positive size, m");
  if (!(margin >= 0)) throw core::InputError("closing region", "margin", "at least 0 m");
  ClosingRegion r;
  r.pitch = pitch;
  const double tip = g.pad_depth / 2, palm_face = tip - g.finger_length;
  r.min = Vector3d(-(g.max_opening / 2 + g.finger_thickness), -(g.finger_width / 2 + margin),
                   palm_face - margin);
  r.max = Vector3d(-r.min.x(), -r.min.y(), tip + margin);
  for (int a = 0; a < 3; ++a)
    r.cells[a] = std::max(1, static_cast<int>(std::ceil((r.max[a] - r.min[a]) / pitch - 1e-9)));
  for (const int a : kAlong)
    if (static_cast<long>(r.cells[kPlane[a][0]]) * r.cells[kPlane[a][1]] > 100000)
      throw core::InputError("closing region", "pitch",
                             "at most 100 000 cells a projection (a coarser pitch)");
  return r;
}

void closing_region_input(const ClosingRegion& r, const std::vector<Vector3d>& points,
                          const std::vector<Vector3d>& normals, const geometry::Pose& T_F_gripper,
                          float* out) {
  std::fill(out, out + r.size(), 0.f);
  const geometry::Pose T = T_F_gripper.inverse();
  // Per projection: occupancy, the nearest depth (kept as 1 - depth while filling, so that the
  // largest wins and 0 stays empty), the normal's |x| of that nearest point.
  std::vector<float*> plane(3);
  float* at = out;
  for (int k = 0; k < 3; ++k) {
    plane[static_cast<std::size_t>(k)] = at;
    const int a = kAlong[k];
    at += 3 * r.cells[kPlane[a][0]] * r.cells[kPlane[a][1]];
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vector3d q = T * points[i];
    Eigen::Vector3i c;
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      c[a] = static_cast<int>(std::floor((q[a] - r.min[a]) / r.pitch));
      inside = c[a] >= 0 && c[a] < r.cells[a];
    }
    if (!inside) continue;
    const float facing = static_cast<float>(std::abs((T.linear() * normals[i]).x()));
    for (int k = 0; k < 3; ++k) {
      const int a = kAlong[k], u = kPlane[a][0], v = kPlane[a][1];
      const int n = r.cells[u] * r.cells[v], cell = c[u] * r.cells[v] + c[v];
      // Depth from the near face: for the approach, the fingertips' side (+z) is near.
      const double t = (q[a] - r.min[a]) / (r.max[a] - r.min[a]);
      const float close = static_cast<float>(a == 2 ? t : 1 - t);
      float* p = plane[static_cast<std::size_t>(k)];
      p[cell] = 1.f;
      if (close > p[n + cell]) p[n + cell] = close, p[2 * n + cell] = facing;
    }
  }
  // Stored as depth: 0 at the near face, 1 at the far one (empty cells 0).
  for (int k = 0; k < 3; ++k) {
    const int a = kAlong[k], n = r.cells[kPlane[a][0]] * r.cells[kPlane[a][1]];
    float* p = plane[static_cast<std::size_t>(k)];
    for (int cell = 0; cell < n; ++cell)
      if (p[cell] > 0) p[n + cell] = 1.f - p[n + cell];
  }
}

}  // namespace tograsp::grasp
