#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/shapes.hpp"

namespace tograsp::geometry {
namespace {

using Eigen::Vector3d;

TEST(DistanceField, SphereDistancesSignsAndNormals) {
  const Vector3d c(0.01, 0.02, -0.03);
  const double r = 0.04;
  const Mesh sphere = capsule_mesh(c, c, r, 48, 16);
  const DistanceField sdf(sphere, 0.002, 0.04);
  core::Rng rng(2);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p =
        c + Vector3d(rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08));
    const double truth = (p - c).norm() - r;
    Vector3d grad;
    const double d = sdf.distance(p, &grad);
    worst = std::max(worst, std::abs(d - truth));
    if (std::abs(truth) > 0.004) {
      ASSERT_EQ(d > 0, truth > 0) << p.transpose();
    }
    if ((p - c).norm() > 0.01 && std::abs(truth) < 0.02) {
      EXPECT_GT(grad.normalized().dot((p - c).normalized()), 0.95);
    }
  }
  // The mesh is a 48-gon approximation: its facets lie up to ~0.4 mm inside the sphere.
  EXPECT_LT(worst, 0.0025);
  // Outside the grid, the distance keeps growing.
  EXPECT_GT(sdf.distance(c + Vector3d(0.3, 0, 0)), 0.2);
}

TEST(DistanceField, ClosestPointOnTriangleRegions) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(tograsp::testing::near_matrix(
      closest_point_on_triangle(Vector3d(0.2, 0.2, 1), a, b, c), Vector3d(0.2, 0.2, 0), 1e-12));
  EXPECT_TRUE(tograsp::testing::near_matrix(closest_point_on_triangle(Vector3d(-1, -1, 0), a, b, c),
                                            a, 1e-12));
  EXPECT_TRUE(tograsp::testing::near_matrix(closest_point_on_triangle(Vector3d(1, 1, 0), a, b, c),
                                            Vector3d(0.5, 0.5, 0), 1e-12));
  EXPECT_TRUE(tograsp::testing::near_matrix(
      closest_point_on_triangle(Vector3d(0.5, -2, 3), a, b, c), Vector3d(0.5, 0, 0), 1e-12));
}

// A ray through a 10 cm cube meets its near face at 4 cm; over a list of faces it meets only
// those listed (the far face at 14 cm without the near one's two triangles), none over none.
TEST(DistanceField, FirstHitOverAllFacesOrAListOfThem) {
  const Mesh cube = box_mesh(Vector3d::Zero(), Vector3d::Constant(0.05));
  const Vector3d from(-0.09, 0.01, 0.02), along = Vector3d::UnitX();
  std::size_t near_face = 0;
  EXPECT_NEAR(first_hit(cube, from, along, &near_face), 0.04, 1e-12);
  std::vector<std::size_t> all(cube.faces.size()), others;
  for (std::size_t f = 0; f < all.size(); ++f) {
    all[f] = f;
    const auto& t = cube.faces[f];
    if (cube.vertices[t[0]].x() + cube.vertices[t[1]].x() + cube.vertices[t[2]].x() > -0.149)
      others.push_back(f);  // every face but the two of the x = -0.05 side
  }
  std::size_t face = cube.faces.size();
  EXPECT_NEAR(first_hit(cube, all, from, along, &face), 0.04, 1e-12);
  EXPECT_EQ(face, near_face);
  EXPECT_NEAR(first_hit(cube, others, from, along, &face), 0.14, 1e-12);
  EXPECT_GT(cube.vertices[cube.faces[face][0]].x(), 0.049);
  EXPECT_LT(first_hit(cube, {}, from, along), 0);
}

}  // namespace
}  // namespace tograsp::geometry
