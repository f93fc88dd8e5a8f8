#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/grasp/closing_region.hpp"

namespace tograsp::grasp {
namespace {

using Eigen::Vector3d;

// Points on the faces of the box [lo, hi] (gripper frame) every millimetre, outward normals.
void box_surface(const Vector3d& lo, const Vector3d& hi, std::vector<Vector3d>& points,
                 std::vector<Vector3d>& normals) {
  for (int a = 0; a < 3; ++a)
    for (const int side : {0, 1}) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      for (double s = lo[u]; s <= hi[u] + 1e-9; s += 0.001)
        for (double t = lo[v]; t <= hi[v] + 1e-9; t += 0.001) {
          Vector3d p;
          p[a] = side ? hi[a] : lo[a], p[u] = s, p[v] = t;
          points.push_back(p);
          normals.push_back((side ? 1.0 : -1.0) * Vector3d::Unit(a));
        }
    }
}

// A 12 mm box between the Franka Hand's pads, its faces a tenth of a millimetre inside cell
// boundaries: each projection is 1 in exactly the cells the box covers and 0 in the cells beside
// them; the projection along x sees the -x face, facing the closing axis, at its depth.
TEST(ClosingRegion, ABoxBetweenThePadsFillsItsCellsAtTheMillimetre) {
  const auto r = closing_region(Gripper::builtin());
  EXPECT_TRUE(testing::near_matrix(r.min, Vector3d(-0.05, -0.02, -0.0475), 1e-12));
  EXPECT_TRUE(testing::near_matrix(r.max, Vector3d(0.05, 0.02, 0.0175), 1e-12));
  EXPECT_EQ(r.cells, Eigen::Vector3i(50, 20, 33));
  EXPECT_EQ(r.size(), 3 * (50 * 20 + 50 * 33 + 20 * 33));
  // Cells [-6, 6) mm along x and y; along z the cells start at -47.5 mm: [-5.5, 6.5).
  const Vector3d lo(-0.0059, -0.0059, -0.0054), hi(0.0059, 0.0059, 0.0064);
  std::vector<Vector3d> points, normals;
  box_surface(lo, hi, points, normals);
  // The same points seen from an object frame the gripper sits in, turned and moved.
  geometry::Pose T = geometry::Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).matrix();
  T.translation() = Vector3d(0.3, -0.1, 0.2);
  for (auto& p : points) p = T * p;
  for (auto& n : normals) n = T.linear() * n;
  std::vector<float> in(static_cast<std::size_t>(r.size()));
  closing_region_input(r, points, normals, T, in.data());
  const auto cell = [&](int axis, int c) {
    return (axis == 2 ? -0.0475 : axis == 1 ? -0.02 : -0.05) + 0.002 * c;
  };
  const auto inside = [&](int axis, int c) {
    return cell(axis, c) >= lo[axis] - 0.001 && cell(axis, c) + 0.002 <= hi[axis] + 0.001;
  };
  // Along z (x by y), then along y (x by z), then along x (y by z).
  const int planes[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  std::size_t at = 0;
  for (const auto& pl : planes) {
    const int nu = r.cells[pl[0]], nv = r.cells[pl[1]], n = nu * nv;
    int filled = 0;
    for (int u = 0; u < nu; ++u)
      for (int v = 0; v < nv; ++v) {
        const float occ = in[at + static_cast<std::size_t>(u * nv + v)];
        ASSERT_EQ(occ, inside(pl[0], u) && inside(pl[1], v) ? 1.f : 0.f)
            << "plane " << pl[0] << pl[1] << " cell " << u << "," << v;
        filled += occ > 0;
      }
    EXPECT_EQ(filled, 6 * 6) << pl[0] << pl[1];
    at += 3 * static_cast<std::size_t>(n);
  }
  // Along x, a cell inside: the nearest point is on the -x face, depth (-5.9 + 50) / 100 mm,
  // facing the closing axis fully.
  const std::size_t along_x = 3 * (50 * 20 + 50 * 33), n = 20 * 33;
  const std::size_t c = static_cast<std::size_t>(10 * 33 + 24);  // y in [0, 2), z in [0.5, 2.5) mm
  EXPECT_EQ(in[along_x + c], 1.f);
  EXPECT_NEAR(in[along_x + n + c], (0.05 - 0.0059) / 0.1, 1e-6);
  EXPECT_NEAR(in[along_x + 2 * n + c], 1.f, 1e-6);
  // Along z, the nearest point to the fingertips is the top face (normal +z): not facing x.
  const std::size_t zc = static_cast<std::size_t>(25 * 20 + 10), zn = 50 * 20;
  EXPECT_NEAR(in[zn + zc], (0.0175 - 0.0064) / (0.0175 + 0.0475), 1e-6);
  EXPECT_NEAR(in[2 * zn + zc], 0.f, 1e-6);
}

TEST(ClosingRegion, RefusesBadSizes) {
  TOGRASP_EXPECT_THROW_MSG(closing_region(Gripper::builtin(), 0), core::InputError, "pitch");
  TOGRASP_EXPECT_THROW_MSG(closing_region(Gripper::builtin(), 0.002, -0.001), core::InputError,
                           "margin");
  TOGRASP_EXPECT_THROW_MSG(closing_region(Gripper::builtin(), 0.0001), core::InputError,
                           "100 000 cells");
}

}  // namespace
}  // namespace tograsp::grasp
