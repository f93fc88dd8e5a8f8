#include "tograsp/core/image.hpp"

#include <jpeglib.h>
#include <png.h>
#include <cmath>

#include <algorithm>
#include <csetjmp>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::core {

namespace {

struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
};

[[noreturn]] void jpeg_fail(j_common_ptr info) {
  std::longjmp(reinterpret_cast<JpegError*>(info->err)->jump, 1);
}

// Width and height the JPEG header declares, {0, 0} if libjpeg cannot read one. Nothing with a
// destructor lives between setjmp and the longjmp that may return to it.
std::pair<std::uint64_t, std::uint64_t> jpeg_dimensions(const std::string& data) {
  jpeg_decompress_struct info;
  JpegError error;
  info.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = jpeg_fail;
  std::pair<std::uint64_t, std::uint64_t> size{0, 0};
  if (setjmp(error.jump) == 0) {
    jpeg_create_decompress(&info);
    jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(data.data()),
                 static_cast<unsigned long>(data.size()));
    if (jpeg_read_header(&info, TRUE) == JPEG_HEADER_OK)
      size = {info.image_width, info.image_height};
  }
  jpeg_destroy_decompress(&info);
  return size;
}

// Width and height the PNG header declares, {0, 0} if libpng cannot read one.
std::pair<std::uint64_t, std::uint64_t> png_dimensions(const std::string& data) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  std::pair<std::uint64_t, std::uint64_t> size{0, 0};
  if (png_image_begin_read_from_memory(&image, data.data(), data.size()))
    size = {image.width, image.height};
  png_image_free(&image);
  return size;
}

}  // namespace

cv::Mat read_image(const std::filesystem::path& file, int flags) {
  const std::string data = read_file(file, kMaxImageBytes);
  // PNG and JPEG only, whose headers we check: OpenCV's other decoders (found by fuzz/) take
  // some bytes for an image of hundreds of megabytes.
  const bool png = data.rfind("\x89PNG", 0) == 0, jpeg = data.rfind("\xFF\xD8", 0) == 0;
  if (!png && !jpeg) throw InputError(file.string(), "", "a PNG or JPEG image");
  const auto [w, h] = png ? png_dimensions(data) : jpeg_dimensions(data);
  if (w == 0 || h == 0)
    throw InputError(file.string(), png ? "PNG header" : "JPEG header",
                     "a readable header with a non-zero width and height");
  if (w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
    throw InputError(file.string(), "width x height",
                     fmt::format("at most {} pixels and {} per side ({} x {} declared)",
                                 kMaxImagePixels, kMaxImageSide, w, h));
  cv::Mat image;
  try {
    image = cv::imdecode(
        cv::Mat(1, static_cast<int>(data.size()), CV_8U, const_cast<char*>(data.data())), flags);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) throw InputError(file.string(), "", "an image OpenCV can decode");
  return image;
}

void write_png(const std::filesystem::path& file, const cv::Mat& image) {
  // OpenCV's PNG encoder fills function-local statics on its first call; their guards' fast path
  // is not instrumented, so ThreadSanitizer would see later calls from other threads read them
  // unordered. The first encode, once and under std::call_once, makes that order visible.
  static std::once_flag first;
  std::call_once(first, [] {
    std::vector<uchar> warm;
    cv::imencode(".png", cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), warm);
  });
  // Encoded in memory, then written as any file: libpng's own writer prints its errors (a full
  // disk) to stderr before OpenCV reports them.
  std::vector<uchar> png;
  bool encoded = false;
  try {
    encoded = cv::imencode(".png", image, png);
  } catch (const cv::Exception&) {
  }
  if (!encoded) throw IoError(file.string() + ": cannot encode this image as PNG");
  write_file_atomic(file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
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
      if (!std::isfinite((*series)[i - 1]) || !std::isfinite((*series)[i])) continue;  // none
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
