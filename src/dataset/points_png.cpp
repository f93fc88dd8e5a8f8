#include "tograsp/dataset/points_png.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/image.hpp"

namespace tograsp::dataset {

using core::InputError;
using Eigen::Vector3d;

void write_points_png(const std::filesystem::path& file, const std::vector<Vector3d>& points,
                      const std::vector<Vector3d>& normals) {
  if (points.size() != normals.size()) throw InputError(file.string(), "normals", "one per point");
  if (points.empty()) throw InputError(file.string(), "points", "at least one");
  cv::Mat m(2, static_cast<int>(points.size()), CV_16UC3);
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto& p = m.at<cv::Vec3w>(0, static_cast<int>(i));
    auto& n = m.at<cv::Vec3w>(1, static_cast<int>(i));
    for (int a = 0; a < 3; ++a) {
      if (!(std::abs(points[i][a]) <= kPointsRange))
        throw InputError(file.string(), fmt::format("point {}", i),
                         fmt::format("coordinates within +-{} m", kPointsRange));
      if (!std::isfinite(normals[i][a]))
        throw InputError(file.string(), fmt::format("normal {}", i), "finite components");
      p[a] = static_cast<ushort>(std::lround((points[i][a] + kPointsRange) / kPointsStep));
      n[a] = static_cast<ushort>(std::lround((std::clamp(normals[i][a], -1.0, 1.0) + 1) * 32767.5));
    }
  }
  core::write_png(file, m);
}

void read_points_png(const std::filesystem::path& file, std::vector<Vector3d>& points,
                     std::vector<Vector3d>& normals) {
  const cv::Mat m = core::read_image(file, cv::IMREAD_UNCHANGED);
  if (m.type() != CV_16UC3 || m.rows != 2)
    throw InputError(file.string(), "", "a 16-bit 3-channel PNG of 2 rows (points, normals)");
  points.assign(static_cast<std::size_t>(m.cols), Vector3d::Zero());
  normals = points;
  for (int i = 0; i < m.cols; ++i) {
    const auto& p = m.at<cv::Vec3w>(0, i);
    const auto& n = m.at<cv::Vec3w>(1, i);
    for (int a = 0; a < 3; ++a) {
      points[static_cast<std::size_t>(i)][a] = p[a] * kPointsStep - kPointsRange;
      normals[static_cast<std::size_t>(i)][a] = n[a] / 32767.5 - 1;
    }
    if (std::abs(normals[static_cast<std::size_t>(i)].norm() - 1) > 1e-3)
      throw InputError(file.string(), fmt::format("normal {}", i), "a unit vector");
  }
}

}  // namespace tograsp::dataset
