#include "tograsp/mine/preprocess.hpp"

#include <algorithm>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/config.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/hands/object.hpp"
#include "tograsp/nets/seg.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// The largest 8-connected region of `binary` (CV_8U, 0/255) of at least `min_pixels`, or empty.
cv::Mat largest_region(const cv::Mat& binary, double min_pixels) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  int best = 0, area = 0;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > area)
      best = i, area = stats.at<int>(i, cv::CC_STAT_AREA);
  }
  if (best == 0 || area < min_pixels) return {};
  return labels == best;
}

void check_colour(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw InputError("pre-processing", "image", "a non-empty 8-bit colour image");
}

class SegPreprocessor : public Preprocessor {
 public:
  SegPreprocessor(const fs::path& dir, std::vector<std::string> categories)
      : model_(dir), dir_(dir), categories_(std::move(categories)) {}
  Detection detect(const cv::Mat& bgr) const override {
    check_colour(bgr);
    return detection_from_probabilities(model_.probabilities(dataset::pad_to_square(bgr)),
                                        model_.classes(), categories_, bgr.size());
  }
  std::string describe() const override { return "segmentation network " + dir_.string(); }

 private:
  nets::SegModel model_;
  fs::path dir_;
  std::vector<std::string> categories_;
};

class OnnxPreprocessor : public Preprocessor {
 public:
  OnnxPreprocessor(const fs::path& yaml, std::vector<std::string> categories)
      : config_(OnnxConfig::load(yaml)), yaml_(yaml), categories_(std::move(categories)) {
    try {
      net_ = cv::dnn::readNetFromONNX(config_.model.string());
    } catch (const cv::Exception& e) {
      throw InputError(config_.model.string(), "",
                       "an ONNX model OpenCV DNN can read (" + std::string(e.msg) + ")");
    }
    if (net_.empty()) throw InputError(config_.model.string(), "", "a non-empty ONNX model");
  }
  Detection detect(const cv::Mat& bgr) const override {
    check_colour(bgr);
    const cv::Mat square = dataset::pad_to_square(bgr);
    cv::Scalar mean;
    for (std::size_t c = 0; c < config_.mean.size() && c < 3; ++c) mean[c] = config_.mean[c];
    // blobFromImage subtracts the mean after swapping, then scales: (x - mean) * scale.
    const cv::Mat blob = cv::dnn::blobFromImage(square, config_.scale,
                                                cv::Size(config_.input_width, config_.input_height),
                                                mean, config_.swap_rb, false, CV_32F);
    cv::Mat out;
    try {
      net_.setInput(blob);
      out = net_.forward(config_.output);
    } catch (const cv::Exception& e) {
      throw InputError(config_.model.string(), "inference", e.msg);
    }
    const int k = static_cast<int>(config_.classes.size());
    if (out.dims != 4 || out.size[0] != 1 || out.size[1] != k) {
      throw InputError(yaml_.string(), "classes",
                       "one entry per channel of the output, which has shape " + shape_text(out));
    }
    const int h = out.size[2], w = out.size[3];
    std::vector<cv::Mat> planes;
    for (int c = 0; c < k; ++c)
      planes.push_back(cv::Mat(h, w, CV_32F, out.ptr<float>(0, c)).clone());
    if (config_.logits) {
      // Softmax over channels, shifted by the per-pixel maximum for stability.
      cv::Mat top = planes[0].clone(), sum = cv::Mat::zeros(h, w, CV_32F);
      for (const auto& p : planes) top = cv::max(top, p);
      for (auto& p : planes) {
        cv::exp(p - top, p);
        sum += p;
      }
      for (auto& p : planes) p /= sum;
    }
    if (h != w) {
      // The network saw the square stretched to w x h; bring its planes back to a square.
      for (auto& p : planes) cv::resize(p, p, cv::Size(std::max(w, h), std::max(w, h)));
    }
    return detection_from_probabilities(planes, config_.classes, categories_, bgr.size());
  }
  std::string describe() const override { return "ONNX model " + config_.model.string(); }

 private:
  static std::string shape_text(const cv::Mat& m) {
    std::string s;
    for (int d = 0; d < m.dims; ++d) s += (d ? " x " : "") + std::to_string(m.size[d]);
    return s;
  }
  OnnxConfig config_;
  fs::path yaml_;
  std::vector<std::string> categories_;
  mutable cv::dnn::Net net_;  // forward() is not const in OpenCV
};

}  // namespace

Detection detection_from_probabilities(const std::vector<cv::Mat>& probabilities,
                                       const std::vector<std::string>& classes,
                                       const std::vector<std::string>& categories,
                                       cv::Size image_size, double min_area) {
  if (probabilities.empty() || probabilities.size() != classes.size())
    throw InputError("pre-processing", "probabilities", "one plane per class");
  const int side = std::max(image_size.width, image_size.height);
  const cv::Rect inside((side - image_size.width) / 2, (side - image_size.height) / 2,
                        image_size.width, image_size.height);
  // Planes back to the square's size, cut to the image, then the most probable class.
  std::vector<cv::Mat> p(probabilities.size());
  cv::Mat best, label(image_size, CV_8U, cv::Scalar(0));
  for (std::size_t c = 0; c < p.size(); ++c) {
    const auto& q = probabilities[c];
    if (q.type() != CV_32F || q.size() != probabilities[0].size() || q.rows != q.cols)
      throw InputError("pre-processing", "probabilities", "square CV_32F planes of one size");
    cv::resize(q, p[c], cv::Size(side, side), 0, 0, cv::INTER_LINEAR);
    p[c] = p[c](inside).clone();
    if (c == 0) {
      best = p[0].clone();
      continue;
    }
    label.setTo(static_cast<int>(c), p[c] > best);
    best = cv::max(best, p[c]);
  }
  std::vector<int> kind(classes.size(), -1);  // -1 background, 0 hand, 1 object
  const int hand_class = nets::class_index(classes, "hand");
  if (hand_class >= 0) kind[hand_class] = 0;
  std::vector<std::pair<int, int>> halves;  // per category present: its class, its tip class
  for (const auto& k : categories) {
    const int base = nets::class_index(classes, k),
              tip = nets::class_index(classes, nets::tip_class(k));
    if (tip >= 0) kind[tip] = 1;
    if (base >= 0) kind[base] = 1, halves.push_back({base, tip});
  }
  cv::Mat hand(image_size, CV_8U, cv::Scalar(0)), object = hand.clone();
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (kind[c] == 0) hand.setTo(255, label == static_cast<int>(c));
    if (kind[c] == 1) object.setTo(255, label == static_cast<int>(c));
  }
  const double min_pixels = std::max(4.0, min_area * image_size.area());
  Detection d;
  d.hand_mask = largest_region(hand, min_pixels);
  d.object_mask = largest_region(object, min_pixels);
  if (d.has_hand()) {
    d.hand_box = cv::boundingRect(d.hand_mask);
    for (std::size_t c = 0; c < classes.size(); ++c)
      if (kind[c] == 0) d.hand_score = cv::mean(p[c], d.hand_mask)[0];
  }
  if (d.has_object()) {
    d.object_box = cv::boundingRect(d.object_mask);
    // The category whose probability, both halves, summed over the region, is largest.
    double top = -1;
    cv::Mat all_objects = cv::Mat::zeros(image_size, CV_32F), all_tips = all_objects.clone();
    bool tips = false;
    for (const auto& [base, tip] : halves) {
      cv::Mat q = p[base];
      if (tip >= 0) q = p[base] + p[tip], all_tips += p[tip], tips = true;
      all_objects += q;
      const double mass = cv::mean(q, d.object_mask)[0];
      if (mass > top) top = mass, d.category = classes[base], d.object_score = mass;
    }
    // Which half, whatever the category: a spoon's handle may look like a knife's.
    if (tips) d.tip = all_tips / cv::max(all_objects, 1e-6);
  }
  return d;
}

OnnxConfig OnnxConfig::load(const fs::path& yaml) {
  const auto c = core::Config::load(yaml);
  c.check_keys({"model", "input_width", "input_height", "scale", "mean", "swap_rb", "output",
                "logits", "classes"});
  OnnxConfig o;
  o.model = c.path("model");
  o.input_width = c.get<int>("input_width");
  o.input_height = c.get<int>("input_height");
  o.scale = c.get_or<double>("scale", o.scale);
  o.mean = c.get_or<std::vector<double>>("mean", {});
  o.swap_rb = c.get_or<bool>("swap_rb", o.swap_rb);
  o.output = c.get_or<std::string>("output", "");
  o.logits = c.get_or<bool>("logits", o.logits);
  o.classes = c.get<std::vector<std::string>>("classes");
  if (o.input_width < 8 || o.input_height < 8 || o.input_width > 4096 || o.input_height > 4096)
    throw InputError(c.where("input_width"), "", "input sizes of 8 to 4096 pixels");
  if (o.mean.size() > 3) throw InputError(c.where("mean"), "", "at most 3 values");
  if (o.classes.size() < 2) throw InputError(c.where("classes"), "", "at least two classes");
  if (!std::count(o.classes.begin(), o.classes.end(), "hand"))
    throw InputError(c.where("classes"), "", "a channel named 'hand'");
  if (!fs::is_regular_file(o.model))
    throw InputError(c.where("model"), o.model.string(), "an existing file");
  return o;
}

namespace {

class MediaPipePreprocessor : public Preprocessor {
 public:
  explicit MediaPipePreprocessor(const fs::path& dir) : dir_(dir), detector_(dir) {}

  Detection detect(const cv::Mat& bgr) const override {
    Detection d;
    const auto hands = detector_.detect(bgr);
    if (hands.empty()) return d;
    const hands::Hand& h = hands[0];
    d.landmarks = h;
    d.hand_mask = hands::hand_mask(h, bgr.size());
    d.hand_box = cv::boundingRect(d.hand_mask);
    d.hand_score = h.presence;
    const cv::Mat object = hands::held_object_mask(bgr, h);
    if (object.empty()) return d;
    d.object_mask = object;
    d.object_box = cv::boundingRect(object);
    d.object_score = 1;  // GrabCut gives no probability
    return d;
  }
  std::string describe() const override {
    return "MediaPipe Hands (" + dir_.string() + ") and the held object grown from the hand";
  }

 private:
  fs::path dir_;
  hands::Detector detector_;
};

}  // namespace

std::unique_ptr<Preprocessor> open_mediapipe_preprocessor(const fs::path& dir) {
  return std::make_unique<MediaPipePreprocessor>(dir);
}

std::unique_ptr<Preprocessor> open_preprocessor(const fs::path& path,
                                                const std::vector<std::string>& categories) {
  if (fs::is_directory(path) && fs::exists(path / "seg.pt"))
    return std::make_unique<SegPreprocessor>(path, categories);
  const std::string ext = path.extension().string();
  if (fs::is_regular_file(path) && (ext == ".yaml" || ext == ".yml"))
    return std::make_unique<OnnxPreprocessor>(path, categories);
  throw InputError(path.string(), "pre-processor",
                   "a segmentation model directory (with seg.pt) or an ONNX description (.yaml)");
}

}  // namespace tograsp::mine
