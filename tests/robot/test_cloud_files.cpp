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

}  // namespace
