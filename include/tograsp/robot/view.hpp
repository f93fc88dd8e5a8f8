#pragma once
// An RGB-D view as the robot side reads it: an organised grid of camera-frame points (OpenCV
// camera frame, metres, NaN where the sensor saw nothing), its colours and the pinhole
// intrinsics. Sources: a PCD / PLY cloud (read with PCL), a depth image + RGB + intrinsics
// YAML, or a rendered frame.
#include <filesystem>
#include <opencv2/core.hpp>

#include "tograsp/render/renderer.hpp"

namespace tograsp::robot {

struct Intrinsics {
  render::Camera camera;      // fx, fy, cx, cy, width, height; T_world_camera unused
  double depth_scale = 1e-3;  // metres per unit of an integer depth image
};
// Keys fx, fy, cx, cy (pixels), width, height, optional depth_scale. Throws InputError naming
// the file and the missing, unknown or invalid key.
Intrinsics load_intrinsics(const std::filesystem::path& yaml);
void save_intrinsics(const Intrinsics& intrinsics, const std::filesystem::path& yaml);

struct View {
  cv::Mat rgb;      // CV_8UC3 BGR, height x width
  cv::Mat points;   // CV_32FC3, camera frame (m), NaN where there is no depth
  cv::Mat normals;  // CV_32FC3, camera frame, given with the cloud; empty: estimated (segment)
  render::Camera camera;
  // The input's own frame, when it is not the camera's: a PCD's VIEWPOINT, a virtual camera
  // for an object scan, and for clouds with z pointing backwards (OpenGL's x right, y up, as
  // some Kinect recordings are) a turn by 180 degrees about x.
  geometry::Pose T_input_camera = geometry::Pose::Identity();

  int valid_points() const;
};

// A PCD or PLY cloud (OpenCV camera frame, or OpenGL's, detected by most points having z < 0
// and turned into OpenCV's; a PCD's VIEWPOINT, when not the identity, is the camera's pose in
// the points' frame). An organised cloud keeps its grid; without `intrinsics` they are fitted to
// its points (least squares of the pinhole model). An unorganised cloud is projected into an
// image with `intrinsics`, or, without them, through a pinhole at the viewpoint looking along
// +z, sized to hold every point at about one point per pixel (the viewpoint the completion
// along camera rays needs). A cloud with no viewpoint whose points lie on every side of the
// origin (under 95 % in front, under 95 % behind: an object scanned alone) is seen from a
// virtual camera outside it, along its axis of least spread. `T_input_camera` keeps the way
// back. Colours come from the rgb / rgba field (grey without one). Throws InputError for a
// missing, unreadable or empty file, a cloud without a finite point, a VIEWPOINT that is not
// a pose, or a missing camera.
View load_cloud(const std::filesystem::path& file, const Intrinsics* intrinsics);

// A cloud in memory, as a PCD or PLY file holds one. `points` CV_32FC3, height x width (height
// 1: unorganised), metres, non-finite for no point; `colours` CV_8UC3 BGR and `normals`
// CV_32FC3 of the same size, or empty (grey; estimated); `T_input_sensor` the sensor's pose in
// the points' frame (a PCD's VIEWPOINT).
struct Cloud {
  cv::Mat points, colours, normals;
  geometry::Pose T_input_sensor = geometry::Pose::Identity();
};
// The view of a cloud, read exactly as load_cloud reads a file's (the input is not modified).
// Throws InputError naming `where` and the field for wrong types or sizes, more than
// core::kMaxCloudPoints points, a viewpoint that is not a rigid pose, and as load_cloud.
View view_of_cloud(const Cloud& cloud, const Intrinsics* intrinsics, const std::string& where);
// A depth image (16-bit PNG in depth_scale units, or 32-bit float TIFF / EXR in metres; 0 =
// no depth) and an RGB image of the intrinsics' size. Throws InputError naming the file whose
// size, type or content does not fit.
View load_depth(const std::filesystem::path& depth, const std::filesystem::path& rgb,
                const Intrinsics& intrinsics);
// The same from images in memory: `depth` CV_16U (depth_scale units) or CV_32F (metres), `rgb`
// CV_8UC3 BGR; errors name `depth_name` or `rgb_name`.
View view_of_depth(const cv::Mat& depth, const cv::Mat& rgb, const Intrinsics& intrinsics,
                   const std::string& depth_name, const std::string& rgb_name);
// The view of a frame rendered through `camera`: its depth back-projected, the intrinsics in
// OpenCV's convention (pixel centres at integers, so cx and cy half a pixel less).
View view_of_frame(const render::Frame& frame, const render::Camera& camera);

// The depth as 16-bit PNG in millimetres (0 = none), for simulated views on disk.
void save_depth_png(const View& view, const std::filesystem::path& png);

}  // namespace tograsp::robot
