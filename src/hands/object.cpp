#include "tograsp/hands/object.hpp"

#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"

namespace tograsp::hands {
namespace {

cv::Point pixel(const Eigen::Vector3d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

// A finger's width in pixels: a fifth of the palm's width (index to little knuckle).
int finger_width(const Hand& h) {
  return std::max(2, static_cast<int>((h.landmarks[5] - h.landmarks[17]).head<2>().norm() / 5));
}

}  // namespace

cv::Mat hand_mask(const Hand& h, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> palm;
  for (const int k : {0, 1, 2, 5, 9, 13, 17}) palm.push_back(pixel(h.landmarks[k]));
  std::vector<cv::Point> hull;
  cv::convexHull(palm, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  const int w = finger_width(h);
  for (int finger = 0; finger < 5; ++finger)
    for (int j = 1 + 4 * finger; j < 4 + 4 * finger; ++j)
      cv::line(mask, pixel(h.landmarks[j]), pixel(h.landmarks[j + 1]), cv::Scalar(255), w);
  return mask;
}

cv::Mat held_object_mask(const cv::Mat& bgr, const Hand& h, const ObjectMaskOptions& o) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw core::InputError("image", "", "a non-empty 8-bit BGR image");
  const cv::Size size = bgr.size();
  // Outside the box: background.
  cv::Mat labels(size, CV_8U, cv::Scalar(cv::GC_BGD));
  const Eigen::Vector2d px(size.width, size.height);
  const Eigen::Vector2d c = h.crop.center.cwiseProduct(px),
                        s = h.crop.size.cwiseProduct(px) * o.box_scale;
  cv::Point2f corners[4];
  cv::RotatedRect(cv::Point2f(c.x(), c.y()), cv::Size2f(s.x(), s.y()),
                  static_cast<float>(h.crop.rotation * 180 / M_PI))
      .points(corners);
  std::vector<cv::Point> box(corners, corners + 4);
  cv::fillConvexPoly(labels, box, cv::Scalar(cv::GC_PR_BGD));
  // The seed: the band along the fingers (two finger widths each side of their bones), minus
  // the hand, is probably object and the rest of the box probably background; GrabCut grows it
  // into what looks like it. The hand and the forearm (from the wrist away from the fingers,
  // as wide as 1.5 palms) are background. Measured against a seed at the grasp's centre and a
  // box that is all probable object in docs/hands.md.
  const cv::Mat hand = hand_mask(h, size);
  const int w = finger_width(h);
  cv::Mat seed = cv::Mat::zeros(size, CV_8U);
  for (int finger = 0; finger < 5; ++finger)
    for (int j = 2 + 4 * finger; j < 4 + 4 * finger; ++j)
      cv::line(seed, pixel(h.landmarks[j]), pixel(h.landmarks[j + 1]), cv::Scalar(255), 5 * w);
  seed &= ~hand;
  labels.setTo(cv::Scalar(cv::GC_PR_FGD), seed);
  const Eigen::Vector3d wrist = h.landmarks[0], away = h.landmarks[0] - h.landmarks[9];
  const double palm = (h.landmarks[5] - h.landmarks[17]).head<2>().norm();
  cv::line(labels, pixel(wrist), pixel(wrist + 3 * away), cv::Scalar(cv::GC_BGD),
           std::max(1, static_cast<int>(1.5 * palm)));
  labels.setTo(cv::Scalar(cv::GC_BGD), hand);
  if (cv::countNonZero(labels == cv::GC_PR_FGD) == 0) return {};  // no seed outside the hand
  // GrabCut on the box and a margin of background around it, at most max_side pixels across:
  // a camera's full-size photo costs what a thumbnail does, and the background model is the
  // hand's surroundings rather than the whole room.
  cv::Rect roi = cv::boundingRect(box);
  const int margin = std::max(roi.width, roi.height) / 4;
  roi = cv::Rect(roi.x - margin, roi.y - margin, roi.width + 2 * margin, roi.height + 2 * margin) &
        cv::Rect(cv::Point(0, 0), size);
  if (roi.empty()) return {};
  const double scale = std::min(1.0, o.max_side / std::max(roi.width, roi.height));
  cv::Mat image = bgr(roi), window = labels(roi).clone();
  if (scale < 1) {
    cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(window, window, image.size(), 0, 0, cv::INTER_NEAREST);
  }
  if (cv::countNonZero(window == cv::GC_PR_FGD) == 0) return {};
  cv::Mat bg, fg;
  // GrabCut seeds its colour models by k-means from the thread's cv::theRNG(): without a fixed
  // state an image's mask would depend on which images the thread cut before it. The caller's
  // state is given back.
  const std::uint64_t caller_state = cv::theRNG().state;
  cv::theRNG().state = 0x1234abcd;
  cv::grabCut(image, window, cv::Rect(), bg, fg, o.iterations, cv::GC_INIT_WITH_MASK);
  cv::theRNG().state = caller_state;
  cv::Mat found = (window == cv::GC_FGD) | (window == cv::GC_PR_FGD);
  if (scale < 1) cv::resize(found, found, roi.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat object = cv::Mat::zeros(size, CV_8U);
  found.copyTo(object(roi));
  // The region that holds the seed, or failing that the largest.
  cv::Mat components;
  const int n = cv::connectedComponents(object, components, 8, CV_32S);
  if (n <= 1) return {};
  std::vector<int> area(n, 0), on_seed(n, 0);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const int l = components.at<int>(y, x);
      if (l == 0) continue;
      ++area[l];
      if (seed.at<uint8_t>(y, x)) ++on_seed[l];
    }
  int best = 1;
  for (int l = 1; l < n; ++l)
    if (std::make_pair(on_seed[l], area[l]) > std::make_pair(on_seed[best], area[best])) best = l;
  return components == best;
}

}  // namespace tograsp::hands
