// Clouds as PCL writes them (every PCD encoding, PLY ascii and binary) pass the declared-size
// checks and load whole; the same files cut short are refused before PCL reads them.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>

#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/robot/view.hpp"

namespace {

namespace fs = std::filesystem;
using namespace tograsp;

// An organised 16 x 12 grid of points on a plane 0.6 m in front of the camera, each on its
// pixel of camera().
pcl::PointCloud<pcl::PointXYZRGB> plane() {
  pcl::PointCloud<pcl::PointXYZRGB> c(16, 12);
  for (int r = 0; r < 12; ++r)
    for (int k = 0; k < 16; ++k) {
      auto& p = c.at(k, r);
      p.x = 0.006f * (k - 8), p.y = 0.006f * (r - 6), p.z = 0.6f;
      p.r = 200, p.g = static_cast<std::uint8_t>(10 * r), p.b = 50;
    }
  return c;
}

robot::Intrinsics camera() {
  robot::Intrinsics k;
  k.camera.fx = k.camera.fy = 100, k.camera.cx = 8, k.camera.cy = 6;
  k.camera.width = 16, k.camera.height = 12;
  return k;
}

void cut(const fs::path& from, const fs::path& to, std::uintmax_t drop) {
  const std::string bytes = core::read_file(from);
  std::ofstream(to, std::ios::binary) << bytes.substr(0, bytes.size() - drop);
}

TEST(CloudFiles, EveryPclEncodingPassesAndLoadsWhole) {
  const fs::path dir = fs::temp_directory_path() / "tograsp_cloud_files";
  fs::create_directories(dir);
  const auto c = plane();
  const robot::Intrinsics k = camera();
  ASSERT_EQ(pcl::io::savePCDFileASCII((dir / "a.pcd").string(), c), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "b.pcd").string(), c), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed((dir / "c.pcd").string(), c), 0);
  ASSERT_EQ(pcl::io::savePLYFileASCII((dir / "a.ply").string(), c), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary((dir / "b.ply").string(), c), 0);
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd", "a.ply", "b.ply"}) {
    SCOPED_TRACE(name);
    const robot::View v = robot::load_cloud(dir / name, &k);
    EXPECT_EQ(v.valid_points(), 16 * 12);
    // A tenth of the data gone: refused, naming the file; binary data by the header check (an
    // ASCII body is only bounded below, at 2 bytes a value, so PCL's reader finds that one).
    const std::string cut_name = std::string("cut-") + name;
    cut(dir / name, dir / cut_name, fs::file_size(dir / name) / 10);
    const bool ascii = name[0] == 'a';
    try {
      robot::load_cloud(dir / cut_name, &k);
      ADD_FAILURE() << "a truncated cloud was read";
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(cut_name), std::string::npos) << what;
      EXPECT_NE(what.find(ascii ? "readable" : "bytes after the header"), std::string::npos)
          << what;
    }
  }
  fs::remove_all(dir);
}

// Without intrinsics an unorganised cloud is seen from its origin: every point of the plane gets
// a pixel of its own, on its ray; a scan centred on the origin (half of it behind) is refused.
TEST(CloudFiles, UnorganisedCloudWithoutIntrinsicsIsSeenFromItsOrigin) {
  const fs::path dir = fs::temp_directory_path() / "tograsp_cloud_unorganised";
  fs::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZRGB> flat;
  for (const auto& p : plane()) flat.push_back(p);  // width 192, height 1
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "u.pcd").string(), flat), 0);
  const robot::View v = robot::load_cloud(dir / "u.pcd", nullptr);
  EXPECT_EQ(v.valid_points(), 16 * 12);
  EXPECT_NEAR(v.camera.fx, 107.9, 0.5);  // sqrt(192 points / (0.15 x 0.11) of tan-space)
  EXPECT_EQ(v.camera.width, 20);
  EXPECT_EQ(v.camera.height, 15);
  for (int r = 0; r < v.points.rows; ++r)
    for (int c = 0; c < v.points.cols; ++c) {
      const auto& q = v.points.at<cv::Vec3f>(r, c);
      if (!std::isfinite(q[2])) continue;
      const auto uv = v.camera.project(Eigen::Vector3d(q[0], q[1], q[2]));
      EXPECT_LE(std::abs(uv.x() - c), 0.5 + 1e-6);
      EXPECT_LE(std::abs(uv.y() - r), 0.5 + 1e-6);
    }
  pcl::PointCloud<pcl::PointXYZRGB> around = flat;
  for (std::size_t i = 0; i < around.size(); i += 2) around[i].z = -around[i].z;
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "around.pcd").string(), around), 0);
  try {
    robot::load_cloud(dir / "around.pcd", nullptr);
    ADD_FAILURE() << "a cloud around its origin was projected";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in front of it (z > 0; here 96 of 192)"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
