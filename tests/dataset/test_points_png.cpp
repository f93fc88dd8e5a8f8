#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/points_png.hpp"

namespace tograsp::dataset {
namespace {

using Eigen::Vector3d;

// Points and unit normals come back within half a step (10 um) and 2e-5.
TEST(PointsPng, RoundTripsWithinHalfAStep) {
  testing::TempDir dir;
  core::Rng rng(4);
  std::vector<Vector3d> points, normals;
  for (int i = 0; i < 500; ++i) {
    points.emplace_back(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
    normals.push_back(Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized());
  }
  write_points_png(dir.path() / "v.png", points, normals);
  std::vector<Vector3d> p, n;
  read_points_png(dir.path() / "v.png", p, n);
  ASSERT_EQ(p.size(), points.size());
  ASSERT_EQ(n.size(), normals.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LE((p[i] - points[i]).cwiseAbs().maxCoeff(), kPointsStep / 2 + 1e-12) << i;
    EXPECT_LE((n[i] - normals[i]).cwiseAbs().maxCoeff(), 2e-5) << i;
  }
}

TEST(PointsPng, RefusesWhatItCannotHoldAndFilesOfAnotherKind) {
  testing::TempDir dir;
  TOGRASP_EXPECT_THROW_MSG(
      write_points_png(dir.path() / "far.png", {Vector3d(0.7, 0, 0)}, {Vector3d::UnitZ()}),
      core::InputError, "point 0");
  TOGRASP_EXPECT_THROW_MSG(write_points_png(dir.path() / "n.png", {Vector3d::Zero()}, {}),
                           core::InputError, "one per point");
  std::vector<Vector3d> p, n;
  cv::imwrite((dir.path() / "grey.png").string(), cv::Mat(2, 4, CV_8UC1, cv::Scalar(3)));
  TOGRASP_EXPECT_THROW_MSG(read_points_png(dir.path() / "grey.png", p, n), core::InputError,
                           "16-bit 3-channel PNG of 2 rows");
  cv::imwrite((dir.path() / "zero.png").string(), cv::Mat(2, 4, CV_16UC3, cv::Scalar(0, 0, 0)));
  TOGRASP_EXPECT_THROW_MSG(read_points_png(dir.path() / "zero.png", p, n), core::InputError,
                           "a unit vector");
  TOGRASP_EXPECT_THROW_MSG(read_points_png(dir.path() / "none.png", p, n), core::InputError,
                           "none.png");
}

}  // namespace
}  // namespace tograsp::dataset
