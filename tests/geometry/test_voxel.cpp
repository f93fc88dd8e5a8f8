#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/voxel.hpp"

namespace tograsp::geometry {
namespace {

using Eigen::Vector3d;
using tograsp::testing::TempDir;

// A UV sphere, watertight, outward faces.
Mesh sphere(double r, const Vector3d& c, int rings = 24, int segments = 48) {
  Mesh m;
  m.vertices.push_back(c + Vector3d(0, 0, -r));
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      m.vertices.push_back(c + r * Vector3d(std::sin(th) * std::cos(ph),
                                            std::sin(th) * std::sin(ph), -std::cos(th)));
    }
  }
  m.vertices.push_back(c + Vector3d(0, 0, r));
  auto v = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  const int top = static_cast<int>(m.vertices.size()) - 1;
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(0, v(1, j + 1), v(1, j));
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.faces.emplace_back(v(i, j), v(i, j + 1), v(i + 1, j + 1));
      m.faces.emplace_back(v(i, j), v(i + 1, j + 1), v(i + 1, j));
    }
  }
  for (int j = 0; j < segments; ++j)
    m.faces.emplace_back(top, v(rings - 1, j), v(rings - 1, j + 1));
  return m;
}

TEST(Voxel, FitFrameCentresAndKeepsAspect) {
  Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(0.2, 0.1, 0.05));
  const GridFrame f = fit_frame(box, 50, 1);
  EXPECT_NEAR(f.voxel_size, 0.2 / 48, 1e-8);
  EXPECT_TRUE(tograsp::testing::near_matrix(f.origin + Vector3d::Constant(25 * f.voxel_size),
                                            box.center(), 1e-12));
  EXPECT_THROW(fit_frame(Eigen::AlignedBox3d(), 50, 1), core::InputError);
  EXPECT_THROW(fit_frame(box, 50, 25), core::InputError);
}

TEST(Voxel, SolidSphereFillsItsVolume) {
  const Mesh s = sphere(0.05, Vector3d(0.01, -0.02, 0.3));
  const GridFrame f = fit_frame(bounds(s), 50, 1);
  const VoxelGrid solid = voxelize_solid(s, f);
  const VoxelGrid surface = voxelize_surface(s, f);
  const double voxel_volume = std::pow(f.voxel_size, 3);
  const double true_volume = 4.0 / 3 * M_PI * std::pow(0.05, 3);
  // Solid fill counts every voxel touching the surface, so it overestimates by about a shell.
  EXPECT_GT(solid.count() * voxel_volume, true_volume);
  EXPECT_LT(solid.count() * voxel_volume, 1.25 * true_volume);
  EXPECT_LT(surface.count(), solid.count() / 2);
  // The centre is inside, corners outside, a surface point is on the surface.
  EXPECT_TRUE(solid.at(25, 25, 25));
  EXPECT_FALSE(surface.at(25, 25, 25));
  EXPECT_FALSE(solid.at(1, 1, 1));
  // Every surface sample falls into a surface voxel.
  core::Rng rng(1);
  const auto samples = sample_surface(s, 5000, rng);
  const VoxelGrid from_points = voxelize_points(samples.points, f);
  for (std::size_t i = 0; i < from_points.occupancy.size(); ++i) {
    if (from_points.occupancy[i]) {
      ASSERT_TRUE(surface.occupancy[i]) << i;
    }
  }
}

TEST(Voxel, F1OfSelfIsOneAndOfDisjointShapesIsZero) {
  const Mesh a = sphere(0.05, Vector3d(-0.1, 0, 0));
  const Mesh b = sphere(0.05, Vector3d(0.1, 0, 0));
  Eigen::AlignedBox3d box = bounds(a);
  box.extend(bounds(b));
  const GridFrame f = fit_frame(box, 50, 1);
  const VoxelGrid ga = voxelize_solid(a, f), gb = voxelize_solid(b, f);
  EXPECT_DOUBLE_EQ(f1_score(ga, ga), 1.0);
  EXPECT_DOUBLE_EQ(f1_score(ga, gb), 0.0);
  // Half overlap: a grid and its union with a disjoint copy of itself.
  VoxelGrid both = ga;
  for (std::size_t i = 0; i < both.occupancy.size(); ++i) both.occupancy[i] |= gb.occupancy[i];
  EXPECT_NEAR(f1_score(ga, both), 2.0 * ga.count() / (ga.count() + both.count()), 1e-12);
  EXPECT_THROW(f1_score(ga, VoxelGrid(fit_frame(box, 20, 1))), core::InputError);
}

// The packed pairwise F1 is f1_score on every pair (a 50^3 grid is not a whole number of words).
TEST(Voxel, PairwiseF1IsTheF1OfEveryPair) {
  const Mesh a = sphere(0.05, Vector3d(-0.1, 0, 0)), b = sphere(0.05, Vector3d(0.1, 0, 0));
  const Mesh c = sphere(0.08, Vector3d(-0.05, 0, 0));
  Eigen::AlignedBox3d box = bounds(a);
  box.extend(bounds(b));
  box.extend(bounds(c));
  const GridFrame f = fit_frame(box, 50, 1);
  const std::vector<VoxelGrid> grids = {voxelize_solid(a, f), voxelize_solid(b, f),
                                        voxelize_solid(c, f)};
  const auto f1 = pairwise_f1(grids);
  ASSERT_EQ(f1.size(), 9u);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      EXPECT_NEAR(f1[i * 3 + j], f1_score(grids[i], grids[j]), 1e-12) << i << j;
  EXPECT_GT(f1[2], 0.1);  // a and c overlap
  EXPECT_THROW(pairwise_f1({grids[0], VoxelGrid(fit_frame(box, 20, 1))}), core::InputError);
}

TEST(Voxel, PointCloudFitUsesThePointsBox) {
  std::vector<Vector3d> pts = {{0, 0, 0}, {0.1, 0.05, 0.02}, {0.05, 0.025, 0.01}};
  const GridFrame f = fit_frame(
      [&] {
        Eigen::AlignedBox3d b;
        for (const auto& p : pts) b.extend(p);
        return b;
      }(),
      50, 1);
  const VoxelGrid g = voxelize_points(pts, f);
  EXPECT_EQ(g.count(), 3u);
  // voxel 0.1/48 m; grid centre (25, 25, 25) = box centre (0.05, 0.025, 0.01)
  EXPECT_TRUE(g.at(1, 13, 20));  // min corner: x in the first layer after the padding
  EXPECT_TRUE(g.at(25, 25, 25));
}

TEST(Voxel, BinvoxRoundTripAndCorruptFiles) {
  TempDir tmp;
  const Mesh s = sphere(0.05, Vector3d::Zero());
  const VoxelGrid g = voxelize_solid(s, fit_frame(bounds(s), 32, 2));
  save_binvox(g, tmp / "s.binvox");
  const VoxelGrid back = load_binvox(tmp / "s.binvox");
  EXPECT_EQ(back.n(), 32);
  EXPECT_EQ(back.occupancy, g.occupancy);
  EXPECT_NEAR(back.frame.voxel_size, g.frame.voxel_size, 1e-15);
  EXPECT_TRUE(tograsp::testing::near_matrix(back.frame.origin, g.frame.origin, 1e-15));
  const std::string bytes = core::read_file(tmp / "s.binvox");
  core::write_file_atomic(tmp / "short.binvox", bytes.substr(0, bytes.size() - 10));
  EXPECT_THROW(load_binvox(tmp / "short.binvox"), core::InputError);
  core::write_file_atomic(tmp / "junk.binvox",
                          "\x7f"
                          "ELF garbage");
  EXPECT_THROW(load_binvox(tmp / "junk.binvox"), core::InputError);
  // A header declaring the largest grid over two bytes of runs: refused from the sizes alone.
  core::write_file_atomic(tmp / "lie.binvox",
                          std::string("#binvox 1\ndim 512 512 512\ndata\n\1\377"));
  try {
    load_binvox(tmp / "lie.binvox");
    ADD_FAILURE() << "a binvox file with too little data was read";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "at least 1052690 bytes of runs for 512^3 voxels (the file has 2)"),
              std::string::npos)
        << e.what();
  }
  core::write_file_atomic(tmp / "big.binvox", "#binvox 1\ndim 513 513 513\ndata\n");
  EXPECT_THROW(load_binvox(tmp / "big.binvox"), core::InputError);
  core::write_file_atomic(tmp / "dim.binvox", "#binvox 1\ndim 4 5 4\nscale 1\ndata\n");
  EXPECT_THROW(load_binvox(tmp / "dim.binvox"), core::InputError);
}

TEST(Voxel, YcbKnifeVoxelisesIntoAThinLongGrid) {
  TOGRASP_REQUIRE_DATA(knife, "ycb/knife/textured.obj");
  const Mesh m = load_mesh(knife, {1.0, true});
  const GridFrame f = fit_frame(bounds(m), 50, 1);
  const VoxelGrid solid = voxelize_solid(m, f);
  const VoxelGrid surface = voxelize_surface(m, f);
  EXPECT_GE(solid.count(), surface.count());
  EXPECT_GT(surface.count(), 300u);
  // The longest axis spans exactly n - 2 * pad = 48 voxels, starting after the padding.
  const int axis = [&] {
    int a;
    bounds(m).sizes().maxCoeff(&a);
    return a;
  }();
  int lo = 50, hi = -1;
  for (int x = 0; x < 50; ++x)
    for (int y = 0; y < 50; ++y)
      for (int z = 0; z < 50; ++z) {
        if (!solid.at(x, y, z)) continue;
        const int c = Eigen::Vector3i(x, y, z)[axis];
        lo = std::min(lo, c), hi = std::max(hi, c);
      }
  EXPECT_EQ(lo, 1);
  EXPECT_EQ(hi, 48);
}

}  // namespace
}  // namespace tograsp::geometry
