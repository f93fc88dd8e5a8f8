#pragma once
// Real-image hand detection with MediaPipe Hands' pretrained models (palm detector, then the
// 21-landmark model on the rotated hand crop the palm gives), run by our TFLite loader. The
// pipeline follows MediaPipe's published graphs (docs/hands.md lists every constant and where
// it comes from). Images are OpenCV BGR, 8-bit; "normalized" coordinates are fractions of the
// image's width and height, pixels have their origin at the top-left corner.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace tograsp::hands {

// A palm found by the detector: its box centre and size and 7 keypoints (0 the wrist's
// centre, 2 the middle finger's knuckle), normalized to the image.
struct Palm {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 7> keypoints{};
  double score = 0;
};

// A rotated rectangle, normalized to the image; `rotation` in radians, clockwise on screen.
struct Rect {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  double rotation = 0;
};

struct Hand {
  Palm palm;
  Rect crop;              // the region the landmark model saw
  double presence = 0;    // the landmark model's hand score in [0, 1]
  bool right = false;     // the person's right hand (for an unmirrored photo)
  double handedness = 0;  // confidence of `right` in [0.5, 1]
  // MediaPipe's 21 landmarks (wrist, then 4 per finger from thumb to little finger): x, y in
  // image pixels, z the depth relative to the wrist in the same pixel scale (smaller: nearer).
  std::array<Eigen::Vector3d, 21> landmarks{};
  // The same points in metres, about the hand's centre, axes those of the image.
  std::array<Eigen::Vector3d, 21> world{};
};

// MediaPipe's landmark k is keypoint kFhbOfLandmark[k] of our hand (hand::keypoint_names()).
inline constexpr std::array<int, 21> kFhbOfLandmark = {0,  1,  6, 7,  8,  2,  9, 10, 11, 3, 12,
                                                       13, 14, 4, 15, 16, 17, 5, 18, 19, 20};

struct DetectorOptions {
  bool full = true;             // the full models (false: the lite ones)
  int max_hands = 2;            // hands kept, highest palm score first
  double min_palm_score = 0.5;  // MediaPipe's palm threshold
  double min_presence = 0.5;    // MediaPipe's landmark presence threshold
};

// The 2016 SSD anchor centres of the 192x192 palm detector, normalized.
std::vector<Eigen::Vector2d> palm_anchors();

// Palms from the detector's raw outputs (2016 x 18 box values, 2016 scores before the sigmoid),
// normalized to its 192x192 input: scores >= min_score, then weighted non-maximum suppression
// (IoU > 0.3 merged, weighted by score). Throws InputError on arrays of the wrong size.
std::vector<Palm> decode_palms(const std::vector<float>& boxes, const std::vector<float>& scores,
                               double min_score);

// MediaPipe's hand region from a palm in an image of `width` x `height` pixels: rotated so that
// wrist → middle knuckle points up, squared on its long side, shifted half its height towards
// the fingers and enlarged 2.6 times.
Rect hand_rect(const Palm& palm, int width, int height);

class Detector {
 public:
  // Loads the four models from `model_dir` (scripts/install-deps.sh puts them in
  // models/mediapipe). Throws InputError naming a missing or unreadable model file.
  explicit Detector(const std::filesystem::path& model_dir, DetectorOptions options = {});
  Detector(Detector&&) noexcept;
  ~Detector();

  // Hands in a BGR image (at most max_hands, each with presence >= min_presence). Throws
  // InputError for an empty or non-8-bit-BGR image.
  std::vector<Hand> detect(const cv::Mat& bgr) const;
  // The stages alone: palms normalized to the image, and the landmarks inside a region.
  std::vector<Palm> palms(const cv::Mat& bgr) const;
  Hand landmarks(const cv::Mat& bgr, const Rect& crop) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The image with each hand's crop, palm box, skeleton and label drawn on it.
cv::Mat draw_hands(const cv::Mat& bgr, const std::vector<Hand>& hands);

}  // namespace tograsp::hands
