#include "tograsp/render/colour_map.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "tograsp/objects/sheet.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::render {

Eigen::Vector3f heat_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const Eigen::Vector3f grey(0.82f, 0.82f, 0.82f), yellow(1.0f, 0.85f, 0.1f),
      red(0.85f, 0.05f, 0.05f);
  return t < 0.5 ? grey + (yellow - grey) * static_cast<float>(2 * t)
                 : yellow + (red - yellow) * static_cast<float>(2 * t - 1);
}

Eigen::Vector3f suitable_colour(double t) {
  return t >= 0.5 ? Eigen::Vector3f(0.2f, 0.75f, 0.25f) : Eigen::Vector3f(0.8f, 0.8f, 0.8f);
}

cv::Mat face_value_picture(const geometry::Mesh& mesh, const std::vector<float>& values,
                           const std::function<Eigen::Vector3f(double)>& colour,
                           const std::string& category, const std::string& title) {
  // The back: the object turned half a turn about the image's vertical.
  const Eigen::Matrix3d front = objects::sheet_view(category),
                        back =
                            front * Eigen::AngleAxisd(M_PI, front.row(1).transpose().normalized())
                                        .toRotationMatrix();
  cv::Mat pic;
  cv::hconcat(render_face_values(mesh, values, colour, front, 256),
              render_face_values(mesh, values, colour, back, 256), pic);
  cv::putText(pic, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  return pic;
}

}  // namespace tograsp::render
