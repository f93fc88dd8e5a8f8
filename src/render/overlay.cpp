#include "tograsp/render/overlay.hpp"

#include <opencv2/imgproc.hpp>

namespace tograsp::render {

namespace {
// Parent of each keypoint: the wrist, then per finger MCP <- PIP <- DIP <- TIP.
constexpr int kParent[hand::kKeypoints] = {0,  0, 0,  0,  0, 0,  1,  6, 7,  2, 9,
                                           10, 3, 12, 13, 4, 15, 16, 5, 18, 19};

cv::Point pixel(const Eigen::Vector2d& uv, double scale) {
  return {static_cast<int>(std::lround(uv.x() * scale)),
          static_cast<int>(std::lround(uv.y() * scale))};
}
}  // namespace

void draw_hand(cv::Mat& image, const std::array<Eigen::Vector2d, hand::kKeypoints>& uv,
               const cv::Scalar& bone_colour, double scale) {
  for (const auto& p : uv)
    if (!p.allFinite()) return;  // behind the camera: nothing sensible to draw
  for (int k = 1; k < hand::kKeypoints; ++k)
    cv::line(image, pixel(uv[kParent[k]], scale), pixel(uv[k], scale), bone_colour, 1, cv::LINE_AA);
  for (const auto& p : uv) cv::circle(image, pixel(p, scale), 2, cv::Scalar(0, 0, 255), cv::FILLED);
}

void draw_axes(cv::Mat& image, const Camera& camera, const geometry::Pose& T, double length,
               double scale) {
  const Eigen::Vector2d o = camera.project(T.translation());
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector2d e = camera.project(T.translation() + length * T.linear().col(a));
    if (!o.allFinite() || !e.allFinite()) continue;
    cv::line(image, pixel(o, scale), pixel(e, scale),
             a == 0   ? cv::Scalar(0, 0, 255)
             : a == 1 ? cv::Scalar(0, 200, 0)
                      : cv::Scalar(255, 0, 0),
             2, cv::LINE_AA);
  }
}

void draw_silhouette(cv::Mat& image, const Camera& camera, const geometry::Mesh& mesh,
                     const geometry::Pose& T_camera_mesh, const cv::Scalar& colour, double scale) {
  Scene scene;
  scene.add_instance(scene.add_mesh(mesh, {{Eigen::Vector3f::Ones()}}), T_camera_mesh, 1);
  scene.commit();
  const Frame f = scene.render(camera);
  cv::Mat mask = f.label > 0;
  if (scale != 1) cv::resize(mask, mask, image.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat tinted = image.clone();
  tinted.setTo(colour, mask);
  cv::addWeighted(image, 0.6, tinted, 0.4, 0, image);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(image, contours, -1, colour, 1, cv::LINE_AA);
}

}  // namespace tograsp::render
