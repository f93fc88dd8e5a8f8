#include "tograsp/hands/detect.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/render/overlay.hpp"
#include "tograsp/tflite/model.hpp"

namespace tograsp::hands {
namespace {

using core::InputError;

// palm_detection_cpu.pbtxt (SsdAnchorsCalculator, TensorsToDetectionsCalculator,
// NonMaxSuppressionCalculator) and palm_detection_detection_to_roi.pbtxt.
constexpr int kPalmInput = 192, kAnchors = 2016, kPalmValues = 18, kPalmKeypoints = 7;
constexpr double kScoreClip = 100, kSuppressionIou = 0.3;
constexpr double kRoiScale = 2.6, kRoiShiftY = -0.5;
// hand_landmark_cpu.pbtxt (ImageToTensorCalculator, TensorsToLandmarksCalculator).
constexpr int kLandmarkInput = 224, kLandmarks = 21;
constexpr double kNormalizeZ = 0.4;

// The image as the models take it: RGB floats in [0, 1], NHWC.
tflite::Array to_input(const cv::Mat& bgr, int side) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255);
  tflite::Array a{{1, side, side, 3}, {}};
  a.data.assign(rgb.ptr<float>(), rgb.ptr<float>() + static_cast<std::size_t>(side) * side * 3);
  return a;
}

void check_image(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw InputError("image", "", "a non-empty 8-bit BGR image");
}

double iou(const Palm& a, const Palm& b) {
  const Eigen::Vector2d lo = (a.center - a.size / 2).cwiseMax(b.center - b.size / 2);
  const Eigen::Vector2d hi = (a.center + a.size / 2).cwiseMin(b.center + b.size / 2);
  const Eigen::Vector2d d = (hi - lo).cwiseMax(0.0);
  const double inter = d.x() * d.y(), uni = a.size.prod() + b.size.prod() - inter;
  return uni > 0 ? inter / uni : 0;
}

const tflite::Array& output_named(const tflite::Model& m, const std::vector<tflite::Array>& out,
                                  const std::string& name) {
  for (std::size_t i = 0; i < m.outputs().size(); ++i)
    if (m.outputs()[i].name == name) return out[i];
  throw InputError("hand landmark model", "outputs", "a tensor named " + name);
}

}  // namespace

std::vector<Eigen::Vector2d> palm_anchors() {
  // Two anchors per cell on the stride-8 grid, six (three layers of two) on the stride-16 one:
  // fixed-size anchors, so only their centres matter.
  std::vector<Eigen::Vector2d> anchors;
  for (const auto& [stride, per_cell] : {std::pair{8, 2}, std::pair{16, 6}}) {
    const int cells = (kPalmInput + stride - 1) / stride;
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x)
        for (int k = 0; k < per_cell; ++k)
          anchors.emplace_back((x + 0.5) / cells, (y + 0.5) / cells);
  }
  return anchors;
}

std::vector<Palm> decode_palms(const std::vector<float>& boxes, const std::vector<float>& scores,
                               double min_score) {
  if (boxes.size() != static_cast<std::size_t>(kAnchors) * kPalmValues ||
      scores.size() != static_cast<std::size_t>(kAnchors))
    throw InputError("palm detector", "outputs",
                     fmt::format("{} x {} box values and {} scores (got {} and {})", kAnchors,
                                 kPalmValues, kAnchors, boxes.size(), scores.size()));
  static const std::vector<Eigen::Vector2d> anchors = palm_anchors();
  std::vector<Palm> found;
  for (int i = 0; i < kAnchors; ++i) {
    const double raw = std::clamp<double>(scores[i], -kScoreClip, kScoreClip);
    const double score = 1 / (1 + std::exp(-raw));
    if (score < min_score) continue;
    const float* v = boxes.data() + static_cast<std::size_t>(i) * kPalmValues;
    Palm p;
    p.score = score;
    p.center = anchors[i] + Eigen::Vector2d(v[0], v[1]) / kPalmInput;
    p.size = Eigen::Vector2d(v[2], v[3]) / kPalmInput;
    for (int k = 0; k < kPalmKeypoints; ++k)
      p.keypoints[k] = anchors[i] + Eigen::Vector2d(v[4 + 2 * k], v[5 + 2 * k]) / kPalmInput;
    found.push_back(p);
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const Palm& a, const Palm& b) { return a.score > b.score; });
  // Weighted suppression: each kept palm is the score-weighted mean of those it overlaps.
  std::vector<Palm> kept;
  while (!found.empty()) {
    std::vector<Palm> rest;
    Palm sum;
    for (auto& k : sum.keypoints) k.setZero();
    double weight = 0;
    for (const Palm& p : found) {
      if (iou(found[0], p) <= kSuppressionIou) {
        rest.push_back(p);
        continue;
      }
      weight += p.score;
      sum.center += p.score * p.center;
      sum.size += p.score * p.size;
      for (int k = 0; k < kPalmKeypoints; ++k) sum.keypoints[k] += p.score * p.keypoints[k];
    }
    Palm merged = found[0];
    merged.center = sum.center / weight;
    merged.size = sum.size / weight;
    for (int k = 0; k < kPalmKeypoints; ++k) merged.keypoints[k] = sum.keypoints[k] / weight;
    kept.push_back(merged);
    found = std::move(rest);
  }
  return kept;
}

Rect hand_rect(const Palm& palm, int width, int height) {
  const Eigen::Vector2d px(width, height);
  const Eigen::Vector2d wrist = palm.keypoints[0].cwiseProduct(px);
  const Eigen::Vector2d knuckle = palm.keypoints[2].cwiseProduct(px);
  Rect r;
  r.rotation = M_PI / 2 - std::atan2(-(knuckle.y() - wrist.y()), knuckle.x() - wrist.x());
  r.rotation -= 2 * M_PI * std::floor((r.rotation + M_PI) / (2 * M_PI));  // into [-pi, pi)
  // The shift is along the rectangle's own (rotated) y axis, in pixels.
  const double shift = kRoiShiftY * palm.size.y() * height;
  r.center =
      palm.center + Eigen::Vector2d(-shift * std::sin(r.rotation), shift * std::cos(r.rotation))
                        .cwiseQuotient(px);
  const double side = std::max(palm.size.x() * width, palm.size.y() * height) * kRoiScale;
  r.size = Eigen::Vector2d(side / width, side / height);
  return r;
}

struct Detector::Impl {
  DetectorOptions options;
  tflite::Model palm, landmark;
};

Detector::Detector(const std::filesystem::path& model_dir, DetectorOptions options) {
  const std::string kind = options.full ? "full" : "lite";
  auto load = [&](const std::string& stem) {
    const auto file = model_dir / (stem + "_" + kind + ".tflite");
    if (!std::filesystem::exists(file))
      throw InputError(file.string(), "",
                       "a MediaPipe Hands model (scripts/install-deps.sh installs them)");
    return tflite::Model::load(file);
  };
  impl_ = std::make_unique<Impl>(Impl{options, load("palm_detection"), load("hand_landmark")});
}
Detector::Detector(Detector&&) noexcept = default;
Detector::~Detector() = default;

std::vector<Palm> Detector::palms(const cv::Mat& bgr) const {
  check_image(bgr);
  // Letterboxed into the square input, zeros around, as the palm graph does.
  const double s = static_cast<double>(kPalmInput) / std::max(bgr.cols, bgr.rows);
  const double tx = (kPalmInput - bgr.cols * s) / 2, ty = (kPalmInput - bgr.rows * s) / 2;
  cv::Mat in;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << s, 0, tx, 0, s, ty);
  cv::warpAffine(bgr, in, m, cv::Size(kPalmInput, kPalmInput), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const auto out = impl_->palm.run({to_input(in, kPalmInput)});
  if (out.size() != 2) throw InputError("palm detector", "outputs", "two tensors");
  const bool boxes_first = out[0].data.size() > out[1].data.size();
  std::vector<Palm> palms = decode_palms(
      out[boxes_first ? 0 : 1].data, out[boxes_first ? 1 : 0].data, impl_->options.min_palm_score);
  // From the letterboxed input back to the image's own normalized coordinates.
  const Eigen::Vector2d offset(tx, ty), px(bgr.cols, bgr.rows);
  auto unbox = [&](const Eigen::Vector2d& p) {
    return (p * kPalmInput - offset).cwiseQuotient(px * s);
  };
  for (Palm& p : palms) {
    p.center = unbox(p.center);
    p.size = (p.size * kPalmInput).cwiseQuotient(px * s);
    for (auto& k : p.keypoints) k = unbox(k);
  }
  return palms;
}

Hand Detector::landmarks(const cv::Mat& bgr, const Rect& crop) const {
  check_image(bgr);
  const Eigen::Vector2d px(bgr.cols, bgr.rows);
  const Eigen::Vector2d c = crop.center.cwiseProduct(px), size = crop.size.cwiseProduct(px);
  const double cs = std::cos(crop.rotation), sn = std::sin(crop.rotation);
  // Crop pixel (u, v) -> image pixel: the rectangle's axes scaled to 224 pixels.
  const double ax = size.x() / kLandmarkInput, ay = size.y() / kLandmarkInput;
  const cv::Mat to_image =
      (cv::Mat_<double>(2, 3) << cs * ax, -sn * ay, c.x() - (cs * size.x() - sn * size.y()) / 2,
       sn * ax, cs * ay, c.y() - (sn * size.x() + cs * size.y()) / 2);
  cv::Mat in;
  cv::warpAffine(bgr, in, to_image, cv::Size(kLandmarkInput, kLandmarkInput),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  const tflite::Model& m = impl_->landmark;
  const auto out = m.run({to_input(in, kLandmarkInput)});
  const auto& screen = output_named(m, out, "Identity");
  const auto& presence = output_named(m, out, "Identity_1");
  const auto& handedness = output_named(m, out, "Identity_2");
  const auto& world = output_named(m, out, "Identity_3");
  if (screen.data.size() != 3 * kLandmarks || world.data.size() != 3 * kLandmarks ||
      presence.data.size() != 1 || handedness.data.size() != 1)
    throw InputError("hand landmark model", "outputs", "63 + 1 + 1 + 63 values");
  Hand h;
  h.crop = crop;
  h.presence = presence.data[0];
  // The model names hands as seen in a mirror (a selfie view); its "left" is the person's right.
  const double left = handedness.data[0];
  h.right = left > 0.5;
  h.handedness = std::max(left, 1 - left);
  for (int k = 0; k < kLandmarks; ++k) {
    const double u = screen.data[3 * k], v = screen.data[3 * k + 1], z = screen.data[3 * k + 2];
    h.landmarks[k] = Eigen::Vector3d(
        to_image.at<double>(0, 0) * u + to_image.at<double>(0, 1) * v + to_image.at<double>(0, 2),
        to_image.at<double>(1, 0) * u + to_image.at<double>(1, 1) * v + to_image.at<double>(1, 2),
        z / kLandmarkInput / kNormalizeZ * size.x());
    const Eigen::Vector3d w(world.data[3 * k], world.data[3 * k + 1], world.data[3 * k + 2]);
    h.world[k] = Eigen::Vector3d(cs * w.x() - sn * w.y(), sn * w.x() + cs * w.y(), w.z());
  }
  return h;
}

std::vector<Hand> Detector::detect(const cv::Mat& bgr) const {
  std::vector<Hand> hands;
  for (const Palm& p : palms(bgr)) {
    if (static_cast<int>(hands.size()) >= impl_->options.max_hands) break;
    Hand h = landmarks(bgr, hand_rect(p, bgr.cols, bgr.rows));
    if (h.presence < impl_->options.min_presence) continue;
    h.palm = p;
    hands.push_back(h);
  }
  return hands;
}

cv::Mat draw_hands(const cv::Mat& bgr, const std::vector<Hand>& hands) {
  cv::Mat out = bgr.clone();
  const Eigen::Vector2d px(bgr.cols, bgr.rows);
  for (const Hand& h : hands) {
    const Eigen::Vector2d c = h.crop.center.cwiseProduct(px), s = h.crop.size.cwiseProduct(px);
    cv::Point2f corners[4];
    cv::RotatedRect(cv::Point2f(c.x(), c.y()), cv::Size2f(s.x(), s.y()),
                    static_cast<float>(h.crop.rotation * 180 / M_PI))
        .points(corners);
    for (int k = 0; k < 4; ++k)
      cv::line(out, corners[k], corners[(k + 1) % 4], cv::Scalar(255, 160, 0), 1, cv::LINE_AA);
    const Eigen::Vector2d lo = (h.palm.center - h.palm.size / 2).cwiseProduct(px);
    const Eigen::Vector2d hi = (h.palm.center + h.palm.size / 2).cwiseProduct(px);
    cv::rectangle(out, cv::Point(lo.x(), lo.y()), cv::Point(hi.x(), hi.y()),
                  cv::Scalar(0, 200, 255), 1);
    std::array<Eigen::Vector2d, hand::kKeypoints> uv;
    for (int k = 0; k < kLandmarks; ++k) uv[kFhbOfLandmark[k]] = h.landmarks[k].head<2>();
    render::draw_hand(out, uv, cv::Scalar(0, 255, 0));
    const std::string label = fmt::format("{} {:.2f}", h.right ? "right" : "left", h.presence);
    cv::putText(out, label, cv::Point(lo.x(), std::max(10.0, lo.y() - 3)), cv::FONT_HERSHEY_SIMPLEX,
                0.4, cv::Scalar(0, 200, 255), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace tograsp::hands
