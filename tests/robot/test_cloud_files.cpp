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
  fs::remove_all(dir);
}

// Every view point mapped through T_input_camera is a point of the input (to float precision).
void expect_points_of(const robot::View& v, const pcl::PointCloud<pcl::PointXYZRGB>& input) {
  int checked = 0;
  for (int r = 0; r < v.points.rows; ++r)
    for (int c = 0; c < v.points.cols; ++c) {
      const auto& q = v.points.at<cv::Vec3f>(r, c);
      if (!std::isfinite(q[2])) continue;
      EXPECT_GT(q[2], 0);
      const Eigen::Vector3d p = v.T_input_camera * Eigen::Vector3d(q[0], q[1], q[2]);
      double best = 1e9;
      for (const auto& i : input)
        best = std::min(best, (p - i.getVector3fMap().cast<double>()).norm());
      EXPECT_LT(best, 1e-5);
      ++checked;
    }
  EXPECT_GT(checked, 0);
}

// A PCD's VIEWPOINT is the camera's pose in the points' frame: the view is the camera's, and
// T_input_camera is that pose. A VIEWPOINT that is no pose is refused, naming the key.
TEST(CloudFiles, TheViewpointOfAPcdIsTheCamera) {
  const fs::path dir = fs::temp_directory_path() / "tograsp_cloud_viewpoint";
  fs::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZRGB> world;
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();  // camera in the world
  T.linear() = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.2f, 1, 0.3f).normalized()).matrix();
  T.translation() = Eigen::Vector3f(0.4f, -0.1f, 1.2f);
  for (auto p : plane()) {
    p.getVector3fMap() = T * p.getVector3fMap();
    world.push_back(p);
  }
  world.sensor_origin_ = Eigen::Vector4f(0.4f, -0.1f, 1.2f, 0);
  world.sensor_orientation_ = Eigen::Quaternionf(T.linear());
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "w.pcd").string(), world), 0);
  const robot::View v = robot::load_cloud(dir / "w.pcd", nullptr);
  EXPECT_TRUE(v.T_input_camera.matrix().isApprox(T.matrix().cast<double>(), 1e-5));
  EXPECT_EQ(v.valid_points(), 16 * 12);
  expect_points_of(v, world);

  std::string text = core::read_file(dir / "w.pcd");
  const auto at = text.find("VIEWPOINT");
  text.replace(at, text.find('\n', at) - at, "VIEWPOINT 0 0 0 0 0 0 0");
  std::ofstream(dir / "bad.pcd", std::ios::binary) << text;
  try {
    robot::load_cloud(dir / "bad.pcd", nullptr);
    ADD_FAILURE() << "a zero quaternion was taken as a viewpoint";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pcd: VIEWPOINT: expected a finite translation"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// A cloud around its origin with no viewpoint (an object scanned alone) is seen from a virtual
// camera outside it, along its thinnest axis: the plane's normal here.
TEST(CloudFiles, AScanAroundItsOriginIsSeenFromOutside) {
  const fs::path dir = fs::temp_directory_path() / "tograsp_cloud_scan";
  fs::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZRGB> around;
  for (auto p : plane()) {
    p.z = 0.003f * static_cast<float>(around.size() % 3) - 0.003f;  // z ~ 0: both sides
    around.push_back(p);
  }
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "around.pcd").string(), around), 0);
  const robot::View v = robot::load_cloud(dir / "around.pcd", nullptr);
  const Eigen::Vector3d axis = v.T_input_camera.linear().col(2);
  EXPECT_NEAR(std::abs(axis.z()), 1, 1e-4);  // looking along the plane's normal (within 1 deg)
  EXPECT_GT(std::abs(v.T_input_camera.translation().z()), 0.2);  // from outside
  EXPECT_GT(v.valid_points(), 16 * 12 / 4);  // a pixel for about two points (half hidden)
  expect_points_of(v, around);
  fs::remove_all(dir);
}

// A cloud in memory is read as its file is (the Python module's path): the same view of a
// file with a VIEWPOINT; normals follow the points into the camera frame, one per pixel; the
// caller's arrays stay as they were; wrong sizes and non-rigid viewpoints are refused.
TEST(CloudFiles, ACloudInMemoryIsReadAsItsFile) {
  const fs::path dir = fs::temp_directory_path() / "tograsp_cloud_memory";
  fs::create_directories(dir);
  auto world = plane();
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = Eigen::AngleAxisf(0.5f, Eigen::Vector3f(1, 0.4f, 0).normalized()).matrix();
  T.translation() = Eigen::Vector3f(-0.2f, 0.3f, 0.9f);
  for (auto& p : world) p.getVector3fMap() = T * p.getVector3fMap();
  world.sensor_origin_ << T.translation(), 0;
  world.sensor_orientation_ = Eigen::Quaternionf(T.linear());
  ASSERT_EQ(pcl::io::savePCDFileBinary((dir / "w.pcd").string(), world), 0);
  const auto k = camera();
  const robot::View file = robot::load_cloud(dir / "w.pcd", &k);

  robot::Cloud cloud;
  cloud.points = cv::Mat(12, 16, CV_32FC3);
  cloud.colours = cv::Mat(12, 16, CV_8UC3);
  cloud.normals = cv::Mat(12, 16, CV_32FC3);
  const Eigen::Vector3f normal_camera(0, 0.6f, -0.8f), normal = T.linear() * normal_camera;
  for (int i = 0; i < 12 * 16; ++i) {
    const auto& p = world[static_cast<std::size_t>(i)];
    cloud.points.at<cv::Vec3f>(i) = cv::Vec3f(p.x, p.y, p.z);
    cloud.colours.at<cv::Vec3b>(i) = cv::Vec3b(p.b, p.g, p.r);
    cloud.normals.at<cv::Vec3f>(i) = cv::Vec3f(normal.x(), normal.y(), normal.z());
  }
  cloud.T_input_sensor = T.cast<double>();
  const cv::Mat before = cloud.points.clone();
  const robot::View v = robot::view_of_cloud(cloud, &k, "memory");
  EXPECT_EQ(cv::norm(before, cloud.points, cv::NORM_INF), 0);
  // The file's VIEWPOINT is text of 6-7 digits: the same view to that precision.
  EXPECT_TRUE(v.T_input_camera.isApprox(file.T_input_camera, 1e-5));
  EXPECT_LT(cv::norm(v.points, file.points, cv::NORM_INF), 1e-5);
  EXPECT_EQ(cv::norm(v.rgb, file.rgb, cv::NORM_INF), 0);
  ASSERT_EQ(v.normals.size(), v.points.size());
  const auto& n = v.normals.at<cv::Vec3f>(5, 7);
  EXPECT_NEAR(n[0], normal_camera.x(), 1e-5);
  EXPECT_NEAR(n[1], normal_camera.y(), 1e-5);
  EXPECT_NEAR(n[2], normal_camera.z(), 1e-5);
  EXPECT_TRUE(file.normals.empty());  // files: normals are estimated

  auto refused = [&](robot::Cloud c, const std::string& want) {
    try {
      robot::view_of_cloud(c, &k, "memory");
      ADD_FAILURE() << "accepted: " << want;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  robot::Cloud bad = cloud;
  bad.colours = cv::Mat(1, 5, CV_8UC3);
  refused(bad, "memory: colours: expected one 8-bit colour per point");
  bad = cloud;
  bad.normals = cv::Mat(12, 16, CV_8UC3);
  refused(bad, "memory: normals: expected one normal per point");
  bad = cloud;
  bad.T_input_sensor.linear() *= 2;
  refused(bad, "memory: viewpoint: expected a rigid pose");
  bad = cloud;
  bad.points = cv::Mat(12, 16, CV_64FC3);
  refused(bad, "memory: points: expected a non-empty array of float 3-vectors");
  fs::remove_all(dir);
}

}  // namespace
