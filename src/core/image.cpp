#include "tograsp/core/image.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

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

}  // namespace tograsp::core
