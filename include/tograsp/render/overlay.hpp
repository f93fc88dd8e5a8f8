#pragma once
// Drawing labels and estimates on BGR images (dataset sheets, HOPS predictions). Pixel
// coordinates are those of the image before `scale`, the factor it was enlarged by.
#include <array>
#include <opencv2/core.hpp>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::render {

// The 21 keypoints (FHB order) as dots joined by the hand's bones.
void draw_hand(cv::Mat& image, const std::array<Eigen::Vector2d, hand::kKeypoints>& uv,
               const cv::Scalar& bone_colour, double scale = 1);
// Object axes from the origin of T_camera_object: x red, y green, z blue, `length` metres.
// Camera frame = world frame of `camera`.
void draw_axes(cv::Mat& image, const Camera& camera, const geometry::Pose& T_camera_object,
               double length, double scale = 1);
// The silhouette of `mesh` at T_camera_mesh, tinted and outlined in `colour`.
void draw_silhouette(cv::Mat& image, const Camera& camera, const geometry::Mesh& mesh,
                     const geometry::Pose& T_camera_mesh, const cv::Scalar& colour,
                     double scale = 1);

}  // namespace tograsp::render
