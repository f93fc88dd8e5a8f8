#pragma once
// HOPS inputs from an image that was not rendered by us (a photo, an activity frame): X, the
// hand crop X_H^c, the object-only image X_O and its crop X_O^c, as the paper builds them from
// a hand box and an object mask (Sec. III-A4).
#include <opencv2/core.hpp>

#include "tograsp/render/renderer.hpp"

namespace tograsp::dataset {

struct NetworkInput {
  cv::Mat x, hand_crop, object_only, object_crop;  // BGR, image_size and crop_size squares
  cv::Rect hand_box, object_box;                   // in pixels of x
  render::Camera camera;                           // intrinsics of x (same camera frame)
};

// Pads `image` (BGR) to a square by repeating its edges, resizes it to image_size, keeps the
// pixels of `object_mask` (non-zero, the image's size) on white for X_O, and crops both around
// the hand box and the mask's box. An empty `object_mask` means no object (hand-only data):
// X_O and X_O^c are then white. `camera`: the intrinsics of `image`. Throws InputError for an
// empty image, a mask of another size or without object pixels, or a hand box outside the
// image.
// `image` padded to a centred square of side max(w, h) by repeating its edges; `offset`
// receives the image's top-left corner in the square. Throws InputError for an empty image.
cv::Mat pad_to_square(const cv::Mat& image, cv::Point* offset = nullptr);

NetworkInput network_input(const cv::Mat& image, const cv::Mat& object_mask,
                           const cv::Rect& hand_box, const render::Camera& camera, int image_size,
                           int crop_size);

}  // namespace tograsp::dataset
