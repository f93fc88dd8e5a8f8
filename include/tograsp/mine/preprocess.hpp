#pragma once
// Pre-processing of activity images (paper Sec. III-A4): the hand, the object's mask and its
// category, from which come X_O, X_O^c and X_H^c. One interface, two implementations: the
// segmentation network trained here (nets/seg.hpp) and a user's ONNX model through OpenCV DNN.
// Both give per-pixel class probabilities over the image padded to a square; the masks are
// the largest connected regions of the hand class and of the object classes.
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/hands/detect.hpp"

namespace tograsp::mine {

struct Detection {
  cv::Mat hand_mask, object_mask;  // CV_8U, 255 inside, the image's size; empty if not found
  cv::Rect hand_box, object_box;   // boxes of the masks, pixels of the image
  std::string category;            // the object's, "" when no object was found
  double hand_score = 0, object_score = 0;  // mean class probability over each mask
  // CV_32F of the image's size: per pixel, the probability that the object seen there is its
  // tip half (the tip classes' share of the object classes, nets::tip_class); empty when the
  // model has no tip classes.
  cv::Mat tip;
  // The real-image hand (MediaPipe's landmarks), from the MediaPipe pre-processor; HOPS's object
  // branch is then given our hand fitted to it instead of HOPS's own.
  std::optional<hands::Hand> landmarks;

  bool has_hand() const { return !hand_mask.empty(); }
  bool has_object() const { return !object_mask.empty(); }
};

// The masks from class probabilities: `probabilities` holds one CV_32F plane per entry of
// `classes` over the square view of an image of `image_size` (pad_to_square, then resized).
// Classes named "hand", one of `categories` or its tip class ("<category>/tip", which tells
// the object's ends apart) count; any other name is background. Regions
// smaller than `min_area` of the image are ignored. Throws InputError for mismatched planes.
Detection detection_from_probabilities(const std::vector<cv::Mat>& probabilities,
                                       const std::vector<std::string>& classes,
                                       const std::vector<std::string>& categories,
                                       cv::Size image_size, double min_area = 2e-4);

class Preprocessor {
 public:
  virtual ~Preprocessor() = default;
  // Throws InputError for an empty or non-colour image.
  virtual Detection detect(const cv::Mat& bgr) const = 0;
  virtual std::string describe() const = 0;  // for logs and reports
};

// The ONNX model description (YAML, docs/formats.md): model file (relative to the YAML),
// input size, pixel scaling, channel order, output name and what each output channel is.
struct OnnxConfig {
  std::filesystem::path model;
  int input_width = 0, input_height = 0;
  double scale = 1.0 / 255;          // pixel value multiplier, after the mean is subtracted
  std::vector<double> mean;          // per channel, in the network's channel order (default 0)
  bool swap_rb = true;               // feed RGB (true) or BGR
  std::string output;                // output blob name ("" = the first output)
  bool logits = true;                // softmax over channels (true) or probabilities already
  std::vector<std::string> classes;  // per output channel: background, hand, a category, ...

  // Throws InputError naming the file and key for a missing or malformed field.
  static OnnxConfig load(const std::filesystem::path& yaml);
};

// Real photos (docs/hands.md): the hand from MediaPipe Hands (`mediapipe_dir` holds its models),
// the held object's mask grown from it (hands::held_object_mask). It does not name the category
// (""): mining takes it from the task. Throws InputError for missing models.
std::unique_ptr<Preprocessor> open_mediapipe_preprocessor(
    const std::filesystem::path& mediapipe_dir);

// `path` is a segmentation model directory (seg.pt) or an ONNX description (.yaml). Throws
// InputError when it is neither, or cannot be loaded.
std::unique_ptr<Preprocessor> open_preprocessor(const std::filesystem::path& path,
                                                const std::vector<std::string>& categories);

}  // namespace tograsp::mine
