#include "tograsp/dataset/network_input.hpp"

#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/dataset/synth.hpp"

namespace tograsp::dataset {

using core::InputError;

cv::Mat pad_to_square(const cv::Mat& image, cv::Point* offset) {
  if (image.empty()) throw InputError("image", "", "a non-empty image");
  const int side = std::max(image.cols, image.rows);
  const int left = (side - image.cols) / 2, top = (side - image.rows) / 2;
  cv::Mat square;
  cv::copyMakeBorder(image, square, top, side - image.rows - top, left, side - image.cols - left,
                     cv::BORDER_REPLICATE);
  if (offset) *offset = {left, top};
  return square;
}

NetworkInput network_input(const cv::Mat& image, const cv::Mat& object_mask,
                           const cv::Rect& hand_box, const render::Camera& camera, int image_size,
                           int crop_size) {
  if (image.empty() || image.type() != CV_8UC3) throw InputError("image", "", "a colour image");
  const bool has_object = !object_mask.empty();
  if (has_object && object_mask.size() != image.size()) {
    throw InputError("object mask", "size",
                     std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                         " pixels, the image's size");
  }
  if ((hand_box & cv::Rect(0, 0, image.cols, image.rows)).area() == 0)
    throw InputError("hand box", "", "a box overlapping the image");
  cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
  if (has_object) {
    cv::Mat grey = object_mask;
    if (grey.channels() != 1) cv::cvtColor(object_mask, grey, cv::COLOR_BGR2GRAY);
    mask = grey != 0;
  }
  if (has_object && cv::countNonZero(mask) == 0)
    throw InputError("object mask", "", "at least one object pixel");

  cv::Point corner;
  const cv::Mat square = pad_to_square(image, &corner);
  const int side = square.cols, left = corner.x, top = corner.y;
  const double s = static_cast<double>(image_size) / side;
  cv::Mat square_mask;
  cv::copyMakeBorder(mask, square_mask, top, side - image.rows - top, left,
                     side - image.cols - left, cv::BORDER_CONSTANT, 0);
  NetworkInput in;
  cv::resize(square, in.x, cv::Size(image_size, image_size), 0, 0,
             side > image_size ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::resize(square_mask, square_mask, cv::Size(image_size, image_size), 0, 0, cv::INTER_NEAREST);
  // A mask that vanishes at this size still marks its pixel.
  if (has_object && cv::countNonZero(square_mask) == 0) square_mask.at<uchar>(0, 0) = 255;
  in.object_only = cv::Mat(image_size, image_size, CV_8UC3, cv::Scalar(255, 255, 255));
  in.x.copyTo(in.object_only, square_mask);
  in.object_box =
      has_object ? cv::boundingRect(square_mask) : cv::Rect(0, 0, image_size, image_size);
  in.hand_box =
      cv::Rect(static_cast<int>((hand_box.x + left) * s), static_cast<int>((hand_box.y + top) * s),
               std::max(1, static_cast<int>(hand_box.width * s)),
               std::max(1, static_cast<int>(hand_box.height * s)));
  in.hand_crop = square_crop(in.x, in.hand_box, crop_size);
  in.object_crop = square_crop(in.object_only, in.object_box, crop_size);
  in.camera = camera;
  in.camera.fx = camera.fx * s, in.camera.fy = camera.fy * s;
  in.camera.cx = (camera.cx + left) * s, in.camera.cy = (camera.cy + top) * s;
  in.camera.width = in.camera.height = image_size;
  return in;
}

}  // namespace tograsp::dataset
