#pragma once
// AprilTag fiducials (libapriltag 3): detection with pose (apriltag_pose), and the tag as a mesh
// for simulated views. Tag frame: origin at the tag's centre, x to the right and y up of the
// tag as its family draws it, z out of the printed face. `size` is the edge of the black
// square (AprilTag's tagsize), metres.
#include <array>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/robot/view.hpp"

namespace tograsp::robot {

struct TagDetection {
  int id = 0;
  geometry::Pose T_camera_tag = geometry::Pose::Identity();
  std::array<Eigen::Vector2d, 4> corners;  // pixels, AprilTag's order
  double margin = 0;                       // AprilTag's decision margin
  double pose_error = 0;                   // object-space error of the pose
};

// Families: tag36h11, tag25h9, tag16h5, tagStandard41h12. Throws InputError for another name
// or a non-positive size. Detections sorted by id.
std::vector<TagDetection> detect_tags(const cv::Mat& bgr, const render::Camera& camera,
                                      const std::string& family, double size);

// Refines a detection with the view's depth: z becomes the normal of the plane fitted (PCL) to
// the points inside the tag's corners, the origin that plane's point on the ray through the
// tag's centre; x keeps its direction within the plane. Monocular tag orientation degrades
// when the tag faces the camera; the depth plane does not. Returns false (detection unchanged)
// with fewer than 30 points on the tag.
bool refine_tag_pose(TagDetection& tag, const View& view);

// The tag `id` of `family` as coplanar quads at z = 0 facing +z, white border included, parts
// "black" and "white". Throws InputError for an unknown family or an id outside it.
geometry::Mesh tag_mesh(const std::string& family, int id, double size);

}  // namespace tograsp::robot
