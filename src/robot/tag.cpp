#include "tograsp/robot/tag.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
}

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <algorithm>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/shapes.hpp"

namespace tograsp::robot {

namespace {

struct Family {
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

// Owns a family of the library's registry.
std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> open_family(
    const std::string& name) {
  static const std::vector<std::pair<std::string, Family>> families = {
      {"tag36h11", {tag36h11_create, tag36h11_destroy}},
      {"tag25h9", {tag25h9_create, tag25h9_destroy}},
      {"tag16h5", {tag16h5_create, tag16h5_destroy}},
      {"tagStandard41h12", {tagStandard41h12_create, tagStandard41h12_destroy}}};
  for (const auto& [n, f] : families)
    if (n == name) return {f.create(), f.destroy};
  throw core::InputError("tag", "family " + name, "tag36h11, tag25h9, tag16h5 or tagStandard41h12");
}

// Debian's libapriltag exports neither matd_destroy nor image_u8_destroy; both objects are
// plain calloc blocks (a matrix with its data inline, an image and its buffer).
void free_matrix(matd_t* m) {
  std::free(m);
}
void free_image(image_u8_t* im) {
  if (im) std::free(im->buf);
  std::free(im);
}

}  // namespace

std::vector<TagDetection> detect_tags(const cv::Mat& bgr, const render::Camera& camera,
                                      const std::string& family, double size) {
  if (!(size > 0)) throw core::InputError("tag", "size", "a positive edge length in metres");
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw core::InputError("tag", "image", "a non-empty 8-bit BGR image");
  auto fam = open_family(family);
  std::unique_ptr<apriltag_detector_t, void (*)(apriltag_detector_t*)> det(
      apriltag_detector_create(), apriltag_detector_destroy);
  apriltag_detector_add_family(det.get(), fam.get());
  det->quad_decimate = 1.0f;  // full resolution: tags of a few tens of pixels in a 640 x 480 view
  det->nthreads = 1;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  std::unique_ptr<zarray_t, void (*)(zarray_t*)> found(apriltag_detector_detect(det.get(), &im),
                                                       apriltag_detections_destroy);
  // AprilTag's tag frame has y down the tag and z into it; ours has y up and z out.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found.get()); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found.get(), i, &d);
    apriltag_detection_info_t info{d, size, camera.fx, camera.fy, camera.cx, camera.cy};
    apriltag_pose_t pose{nullptr, nullptr};
    TagDetection t;
    t.pose_error = estimate_tag_pose(&info, &pose);
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = MATD_EL(pose.R, r, c);
    t.T_camera_tag.linear() = R * flip;
    t.T_camera_tag.translation() =
        Eigen::Vector3d(MATD_EL(pose.t, 0, 0), MATD_EL(pose.t, 1, 0), MATD_EL(pose.t, 2, 0));
    free_matrix(pose.R);
    free_matrix(pose.t);
    t.id = d->id;
    t.margin = d->decision_margin;
    for (int k = 0; k < 4; ++k) t.corners[k] = Eigen::Vector2d(d->p[k][0], d->p[k][1]);
    out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

bool refine_tag_pose(TagDetection& tag, const View& view) {
  std::vector<cv::Point> quad;
  for (const auto& c : tag.corners) quad.emplace_back(cvRound(c.x()), cvRound(c.y()));
  cv::Mat mask(view.points.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(mask, quad, cv::Scalar(255));
  // Keep off the tag's rim, where the depth mixes tag and table edges.
  cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 2);
  pcl::PointCloud<pcl::PointXYZ> pts;
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const auto& p = view.points.at<cv::Vec3f>(r, c);
      if (mask.at<std::uint8_t>(r, c) && std::isfinite(p[2])) pts.emplace_back(p[0], p[1], p[2]);
    }
  if (pts.size() < 30) return false;
  Eigen::Vector4f plane;
  float curvature = 0;
  pcl::computePointNormal(pts, plane, curvature);
  Eigen::Vector3d n = plane.head<3>().cast<double>();
  double d = plane[3];
  const Eigen::Matrix3d R = tag.T_camera_tag.linear();
  if (n.dot(R.col(2)) < 0) n = -n, d = -d;
  // The smallest rotation taking the tag's z onto the plane normal.
  const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(R.col(2), n).toRotationMatrix();
  const Eigen::Vector3d o = tag.T_camera_tag.translation();
  // The ray through the detected centre meets the plane n.x + d = 0 at t o / |o|.
  const double t = -d / n.dot(o.normalized());
  if (!(t > 0)) return false;
  tag.T_camera_tag.linear() = turn * R;
  tag.T_camera_tag.translation() = t * o.normalized();
  return true;
}

geometry::Mesh tag_mesh(const std::string& family, int id, double size) {
  if (!(size > 0)) throw core::InputError("tag", "size", "a positive edge length in metres");
  auto fam = open_family(family);
  if (id < 0 || id >= static_cast<int>(fam->ncodes))
    throw core::InputError("tag", "id " + std::to_string(id),
                           "an id below " + std::to_string(fam->ncodes) + " in " + family);
  std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> img(apriltag_to_image(fam.get(), id),
                                                         free_image);
  const double cell = size / fam->width_at_border;
  const int n = img->width;
  geometry::Mesh m;
  m.part_names = {"black", "white"};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      // A flat quad per cell: image column c to the right (x), row r downwards (-y).
      const Eigen::Vector3d lo((c - n / 2.0) * cell, (n / 2.0 - r - 1) * cell, 0);
      geometry::Mesh q;
      q.vertices = {lo, lo + Eigen::Vector3d(cell, 0, 0), lo + Eigen::Vector3d(cell, cell, 0),
                    lo + Eigen::Vector3d(0, cell, 0)};
      q.faces = {{0, 1, 2}, {0, 2, 3}};
      geometry::append(m, q, img->buf[r * img->stride + c] < 128 ? 0 : 1);
    }
  return m;
}

}  // namespace tograsp::robot
