#pragma once
// The object's points in a view (paper Sec. III-B "Inference": the points near the tag), and
// its canonical frame. Steps, all with PCL: crop (a box in the tag frame, or a camera-frame
// ROI), remove the table plane (RANSAC), remove statistical outliers, keep the largest
// Euclidean cluster, estimate normals (oriented towards the camera).
#include <optional>
#include <vector>

#include "tograsp/geometry/transform.hpp"
#include "tograsp/robot/view.hpp"

namespace tograsp::robot {

struct Box {
  Eigen::Vector3d min, max;
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};
// "xmin,ymin,zmin,xmax,ymax,zmax" in metres; throws InputError naming `what` otherwise.
Box parse_box(const std::string& text, const std::string& what);

struct SegmentOptions {
  // Where the object stands, in the tag frame (the tag lies flat, z up): beside the tag along
  // +y, clear of the tag itself. A bottom above the table is where the object rests (on a
  // stand or rest, whose points below it are left out): the completion behind the visible
  // points stops there (Segmentation::rest_height).
  Box tag_box{Eigen::Vector3d(-0.2, 0.06, -0.02), Eigen::Vector3d(0.2, 0.4, 0.45)};
  double plane_threshold = 0.008;  // RANSAC inlier distance to the table plane, m
  double min_height = 0.004;       // points kept above the table, m
  int outlier_neighbours = 20;     // statistical outlier removal: k and the std multiple
  double outlier_std = 2.0;
  double cluster_tolerance = 0.012;  // Euclidean clustering distance, m
  int min_points = 50;               // fewer object points than this is an error
  int normal_neighbours = 24;
  // With a tag, an object whose footprint's principal variance exceeds `elongated` times the
  // second has its yaw taken from that axis, when within max_yaw_deg of the tag's x.
  double elongated = 4, max_yaw_deg = 45;
  // Without tag or table, the object-frame axis (0 x, 2 z) laid along the points' principal
  // axis: the category's main axis (geometry::main_axis), e.g. a bottle scanned alone.
  int main_axis = 0;
  // The object is the cluster of this rank by size (0: the largest) among those of at least
  // min_points points.
  int cluster_rank = 0;
};

struct Segmentation {
  std::vector<Eigen::Vector3d> points, normals;     // camera frame; normals towards the camera
  std::vector<int> pixels;                          // row * width + column of each point
  Eigen::Vector4d table = Eigen::Vector4d::Zero();  // n.x + d = 0 (camera), n towards the camera
  bool has_table = false;
  double rest_height = 0;  // above the table, m: the object's underside (tag box's bottom, if > 0)
  bool touches_border = false;  // object pixels on the image's outermost rows or columns
  // The object's canonical frame: the tag's when there is one (the object stands in canonical
  // orientation beside it; the yaw of an elongated object is corrected from its points), else
  // z = the table's normal and x the points' principal axis in the table plane, origin at the
  // centroid; with neither, SegmentOptions::main_axis along the principal axis (z: pointing up
  // the image, x towards the camera; x: z towards the camera).
  geometry::Pose T_camera_object = geometry::Pose::Identity();
  struct Counts {
    int valid = 0, cropped = 0, table = 0, outliers = 0, other_clusters = 0, object = 0;
  } counts;
  int clusters = 0;  // clusters of at least min_points points, the object's among them
};

// One cluster the robot side weighed as the object (`grasp --cluster`, GraspOutcome::clusters).
struct ClusterChoice {
  int rank = 0, points = 0;  // by size, 0 the largest
  double length = 0;         // the visible points' longest extent, m
  bool plausible_size = true, touches_border = false;
  float response = 0;  // TOG-T's: the mean of its top 5 % task scores over the candidates
  int valid = 0;       // valid grasps
  bool chosen = false;
};

// With `T_camera_tag`: the tag box; else with `roi` (camera frame) that box; else the whole
// view, the largest cluster above the table (options.cluster_rank: another). Throws InputError
// (naming `where`) when no or too few object points remain, with the stage that lost them, or
// when there is no cluster of that rank.
Segmentation segment_object(const View& view, const std::optional<geometry::Pose>& T_camera_tag,
                            const std::optional<Box>& roi, const SegmentOptions& options,
                            const std::string& where);

}  // namespace tograsp::robot
