#pragma once
// Images on disk and picture sheets, shared by every stage that draws something.
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace tograsp::core {

// Writes `image` as a PNG atomically (temp file + rename). Throws IoError when it cannot.
void write_png(const std::filesystem::path& file, const cv::Mat& image);

// `tiles` (BGR, all the size of the first) in rows of `columns`, on white. Throws InputError
// for no tiles.
cv::Mat tile_grid(const std::vector<cv::Mat>& tiles, int columns);

// A training curve: loss per epoch, train (blue) and validation (orange), as a PNG.
void write_curves_png(const std::filesystem::path& png, const std::vector<double>& train,
                      const std::vector<double>& val);

}  // namespace tograsp::core
