#pragma once
// Images on disk and picture sheets, shared by every stage that draws something.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace tograsp::core {

// Caps on an image read from disk (docs/formats.md, "Limits"): what a camera frame or a photo
// needs many times over, far below what a lying header could make OpenCV allocate.
inline constexpr std::uint64_t kMaxImageBytes = 256ull << 20;
inline constexpr std::uint64_t kMaxImagePixels = 50'000'000;
inline constexpr std::uint64_t kMaxImageSide = 30'000;

// The image in `file` decoded by OpenCV (cv::IMREAD_* `flags`). A PNG's or JPEG's declared
// width and height are read first (libpng, libjpeg) and checked against the caps before
// anything is decoded. Throws InputError naming the file for a missing, over-size, lying or
// undecodable file.
cv::Mat read_image(const std::filesystem::path& file, int flags);

// Writes `image` as a PNG atomically (temp file + rename). Throws IoError when it cannot.
void write_png(const std::filesystem::path& file, const cv::Mat& image);

// `tiles` (BGR, all the size of the first) in rows of `columns`, on white. Throws InputError
// for no tiles.
cv::Mat tile_grid(const std::vector<cv::Mat>& tiles, int columns);

// A training curve: loss per epoch, train (blue) and validation (orange), as a PNG.
void write_curves_png(const std::filesystem::path& png, const std::vector<double>& train,
                      const std::vector<double>& val);

}  // namespace tograsp::core
