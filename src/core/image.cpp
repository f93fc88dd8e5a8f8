#include "tograsp/core/image.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::core {

void write_png(const std::filesystem::path& file, const cv::Mat& image) {
  write_atomic_with(file, [&](const std::filesystem::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw IoError(file.string() + ": cannot write PNG");
  });
}

cv::Mat tile_grid(const std::vector<cv::Mat>& tiles, int columns) {
  if (tiles.empty()) throw InputError("picture", "tiles", "at least one");
  const int cols = std::clamp(columns, 1, static_cast<int>(tiles.size()));
  const int tw = tiles[0].cols, th = tiles[0].rows;
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat grid(rows * th, cols * tw, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    tiles[i].copyTo(
        grid(cv::Rect(static_cast<int>(i % cols) * tw, static_cast<int>(i / cols) * th, tw, th)));
  }
  return grid;
}

void write_curves_png(const std::filesystem::path& png, const std::vector<double>& train,
                      const std::vector<double>& val) {
  const int w = 480, h = 300, pad = 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double hi = 1e-9;
  for (double v : train) hi = std::max(hi, v);
  for (double v : val) hi = std::max(hi, v);
  auto pt = [&](std::size_t i, double v, std::size_t n) {
    const double x = pad + (w - 2 * pad) * (n > 1 ? static_cast<double>(i) / (n - 1) : 0.5);
    return cv::Point(static_cast<int>(x), static_cast<int>(h - pad - (h - 2 * pad) * v / hi));
  };
  cv::line(img, {pad, h - pad}, {w - pad, h - pad}, cv::Scalar(0, 0, 0));
  cv::line(img, {pad, pad}, {pad, h - pad}, cv::Scalar(0, 0, 0));
  for (const auto& [series, colour] :
       {std::pair{&train, cv::Scalar(200, 100, 0)}, std::pair{&val, cv::Scalar(0, 100, 230)}}) {
    for (std::size_t i = 1; i < series->size(); ++i) {
      cv::line(img, pt(i - 1, (*series)[i - 1], series->size()),
               pt(i, (*series)[i], series->size()), colour, 2, cv::LINE_AA);
    }
  }
  cv::putText(img, "loss per epoch: train (blue), validation (orange)", {pad, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  cv::putText(img, cv::format("max %.3g", hi), {4, pad}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
              cv::Scalar(30, 30, 30), 1);
  write_png(png, img);
}

}  // namespace tograsp::core
