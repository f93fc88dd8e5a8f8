#pragma once
// The held object's pixels in a real photo, grown from a detected hand: no network of ours has
// seen a real object, but a holding hand says where one is. GrabCut (OpenCV) separates the
// object from the background inside a box around the hand, with the hand's own pixels as
// background and a band along its fingers as the object's seed (docs/hands.md).
#include <opencv2/core.hpp>

#include "tograsp/hands/detect.hpp"

namespace tograsp::hands {

struct ObjectMaskOptions {
  double box_scale = 1.2;  // the search box: the hand's crop region enlarged this much
  int iterations = 5;      // GrabCut iterations
  double max_side = 256;   // pixels: larger search regions are cut at a lower resolution
};

// The hand's pixels (CV_8U, 255 inside, the image's size): the palm's landmark hull and each
// finger's bones drawn as thick as a finger.
cv::Mat hand_mask(const Hand& hand, cv::Size image_size);

// The held object's pixels (CV_8U, 255 inside, the image's size): the connected region of
// GrabCut's foreground that holds the grasp's seed; empty if there is none. Throws InputError
// for an empty or non-8-bit-BGR image.
cv::Mat held_object_mask(const cv::Mat& bgr, const Hand& hand,
                         const ObjectMaskOptions& options = {});

}  // namespace tograsp::hands
