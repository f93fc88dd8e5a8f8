#pragma once
// The pre-processing network trained here in place of the paper's Mask R-CNN (object mask and
// category) and EgoHands hand detector (Sec. III-A4): a small U-Net labelling every pixel of a
// square image as background, hand or an object of one category. Trained on the synthetic
// images and their masks (tograsp seg train | eval). No LibTorch in this header.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tograsp/nets/distributed.hpp"

namespace tograsp::nets {

struct SegTrainOptions {
  std::filesystem::path data, out;
  int epochs = 6, batch_size = 32;
  double learning_rate = 2e-3;
  int input_size = 128;  // the network's square input, pixels; a multiple of 16
  int width = 16;        // channels of the first level (doubling per level, at most 4x)
  bool augment = true;   // colour jitter and horizontal flips
  bool resume = false;
  int limit = 0;  // at most this many training samples (0: all)
  std::uint64_t seed = 1;
  DistOptions dist;  // ranks and shares of each batch (nets/distributed.hpp)
};

struct SegTrainSummary {
  int epochs_run = 0;
  double last_train_loss = 0, last_val_loss = 0, samples_per_second = 0;
};

// Classes of a segmentation model over `categories`: "background", "hand", the categories (their
// objects' near half along the main axis: handle, bottom), then tip_class of each (the far half:
// blade, bowl, cap), so that mining can tell an object's ends apart in the image.
std::vector<std::string> seg_classes(const std::vector<std::string>& categories);
// "<category>/tip".
std::string tip_class(const std::string& category);
// The index of `name` in `classes`, -1 when it is not one of them.
int class_index(const std::vector<std::string>& classes, const std::string& name);

// The class map (CV_8U, indices into `classes`) of a synthetic mask (dataset::Sample::mask) of an
// object of `category`; its tip half is the category's class when `classes` has no tip class.
cv::Mat seg_truth(const cv::Mat& mask, const std::string& category,
                  const std::vector<std::string>& classes);

// Writes <out>/seg.pt (+ .json, optimizer, metrics.jsonl, training.png) after every epoch.
// Throws InputError for a dataset without masked samples in the train split, bad options, or
// an existing checkpoint without --resume (or one that does not match with it).
SegTrainSummary train_seg(const SegTrainOptions& options);

class SegModel {
 public:
  // Loads <model>/seg.pt. Throws InputError for a missing or foreign checkpoint.
  explicit SegModel(const std::filesystem::path& model);
  ~SegModel();
  SegModel(const SegModel&) = delete;
  SegModel& operator=(const SegModel&) = delete;

  const std::vector<std::string>& classes() const;
  int input_size() const;
  // Class probabilities for a square BGR image (any side, resized to input_size): one CV_32F
  // plane of input_size^2 per class. Throws InputError for an empty or non-square image.
  std::vector<cv::Mat> probabilities(const cv::Mat& bgr) const;
  // The most probable class of each pixel (CV_8U, index into classes()), same input rules.
  cv::Mat labels(const cv::Mat& bgr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SegMetrics {
  int images = 0;
  std::map<std::string, double> iou;  // per class, and "object" for any object class
  double category_accuracy = 0;       // images whose object pixels vote the true category
  // Of the pixels both the truth and the model call object, the share whose end (tip class or
  // not) is right; 0 for a model without tip classes.
  double end_accuracy = 0;
};

// Pixel IoU on the samples of `split` (at most `limit`, 0: all) of a synthetic dataset, with
// the labels at the model's input size. Throws InputError for a dataset without such samples.
SegMetrics evaluate_seg(const SegModel& model, const std::filesystem::path& data,
                        const std::string& split, int limit = 0);

}  // namespace tograsp::nets
