#include "tograsp/dataset/reader.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/synth.hpp"
#include "tograsp/dataset/writer.hpp"

namespace tograsp::dataset {

namespace fs = std::filesystem;
using core::InputError;

Reader::Reader(const fs::path& dir, const ReaderOptions& options) : dir_(dir), options_(options) {
  if (options.batch_size < 1) throw InputError("reader", "batch size", "at least 1");
  if (options.prefetch < 1) throw InputError("reader", "prefetch", "at least 1 batch");
  const nlohmann::json manifest = read_manifest(dir);
  const fs::path mfile = dir / "manifest.json";
  try {
    if (manifest.at("kind").get<std::string>() != "hops") {
      throw InputError(mfile.string(), "kind", "a HOPS dataset (not an activity set)");
    }
    image_size_ = manifest.at("config").at("image_size").get<int>();
    crop_size_ = manifest.at("config").at("crop_size").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(mfile.string(), "config",
                     std::string("image and crop sizes (") + e.what() + ")");
  }
  for (auto& j : read_samples(dir)) {
    try {
      if (!options.split.empty() && j.at("split").get<std::string>() != options.split) continue;
      j.at("files").at("x");
    } catch (const nlohmann::json::exception& e) {
      throw InputError(j.value("shard_dir", dir.string()),
                       "sample " + std::to_string(j.value("index", -1)),
                       std::string("a sample record (") + e.what() + ")");
    }
    shard_of_.push_back(j.at("shard_dir").get<std::string>());
    records_.push_back(std::move(j));
  }
  if (records_.empty()) {
    throw InputError(dir.string(), "split '" + options.split + "'", "at least one sample");
  }
}

Reader::~Reader() {
  stop();
}

int Reader::batches_per_epoch() const {
  return static_cast<int>((records_.size() + options_.batch_size - 1) / options_.batch_size);
}

void Reader::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  stopping_ = false;
  queue_.clear();
  error_ = nullptr;
}

void Reader::start_epoch(int epoch) {
  stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = false;
  }
  worker_ = std::thread([this, epoch] { produce(epoch); });
}

bool Reader::next(Batch& batch) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !queue_.empty() || done_ || error_; });
  if (error_) std::rethrow_exception(error_);
  if (queue_.empty()) return false;
  batch = std::move(queue_.front());
  queue_.pop_front();
  changed_.notify_all();
  return true;
}

void Reader::produce(int epoch) {
  try {
    std::vector<std::size_t> order(records_.size());
    std::iota(order.begin(), order.end(), 0);
    if (options_.shuffle) {
      core::Rng rng = core::Rng(options_.seed).derive("epoch/" + std::to_string(epoch));
      rng.shuffle(order);
    }
    for (std::size_t start = 0; start < order.size(); start += options_.batch_size) {
      const std::size_t n = std::min(order.size() - start, std::size_t(options_.batch_size));
      for (int k = options_.share_first; k < options_.share_first + options_.share_count; ++k) {
        const auto [lo, hi] = core::share(n, options_.shares, k);
        Batch b = make_batch({order.begin() + start + lo, order.begin() + start + hi}, epoch);
        b.global_size = static_cast<int>(n);
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(
            lock, [&] { return stopping_ || static_cast<int>(queue_.size()) < options_.prefetch; });
        if (stopping_) return;
        queue_.push_back(std::move(b));
        changed_.notify_all();
      }
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  changed_.notify_all();
}

namespace {

cv::Mat read_colour(const fs::path& file) {
  return core::read_image(file, cv::IMREAD_COLOR);
}

void jitter_colour(cv::Mat& bgr, double brightness, double contrast, double saturation,
                   bool keep_white) {
  cv::Mat f, grey, v;
  bgr.convertTo(f, CV_32FC3, 1.0 / 255);
  const cv::Scalar mean = cv::mean(f);
  const double grey_mean = (mean[0] + mean[1] + mean[2]) / 3;
  cv::transform(f, grey, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
  cv::cvtColor(grey, grey, cv::COLOR_GRAY2BGR);
  // Saturation about each pixel's grey, contrast about the image's mean grey, then brightness.
  cv::addWeighted(f, saturation, grey, 1 - saturation, 0, v);
  v.convertTo(v, CV_32FC3, contrast * brightness, (1 - contrast) * grey_mean * brightness);
  if (keep_white) {  // masked pixels stay white
    cv::Mat white;
    cv::inRange(bgr, cv::Scalar(255, 255, 255), cv::Scalar(255, 255, 255), white);
    v.setTo(cv::Scalar(1, 1, 1), white);
  }
  v.convertTo(bgr, CV_8UC3, 255);  // saturates to [0, 255]
}

void append_chw(const cv::Mat& bgr, std::vector<float>& out) {
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x)
        out.push_back((bgr.at<cv::Vec3b>(y, x)[2 - c] / 255.0f - 0.5f) / 0.5f);
}

void append_numbers(const nlohmann::json& j, std::vector<float>& out) {
  if (j.is_array()) {
    for (const auto& v : j) append_numbers(v, out);
  } else {
    out.push_back(j.get<float>());
  }
}

}  // namespace

cv::Rect json_box(const nlohmann::json& b) {
  return {b[0].get<int>(), b[1].get<int>(), b[2].get<int>(), b[3].get<int>()};
}

std::array<float, 3> crop_box_features(const cv::Rect& box, int image_size) {
  const cv::Rect sq = square_box(box);
  const double s = image_size;
  return {static_cast<float>((sq.x + sq.width / 2.0) / s * 2 - 1),
          static_cast<float>((sq.y + sq.height / 2.0) / s * 2 - 1),
          static_cast<float>(std::log(sq.width / s))};
}

void append_images(Batch& b, const cv::Mat& x, const cv::Mat& hand_crop, const cv::Mat& object_only,
                   const cv::Mat& object_crop, const cv::Rect& hand_box,
                   const cv::Rect& object_box) {
  for (const cv::Mat* m : {&x, &object_only})
    if (m->rows != b.image_size || m->cols != b.image_size || m->type() != CV_8UC3)
      throw InputError("batch", "X or X_O", std::to_string(b.image_size) + " px square BGR images");
  for (const cv::Mat* m : {&hand_crop, &object_crop})
    if (m->rows != b.crop_size || m->cols != b.crop_size || m->type() != CV_8UC3)
      throw InputError("batch", "X_H^c or X_O^c",
                       std::to_string(b.crop_size) + " px square BGR crops");
  append_chw(x, b.x);
  append_chw(hand_crop, b.hand_crop);
  append_chw(object_only, b.object_only);
  append_chw(object_crop, b.object_crop);
  for (const cv::Rect* box : {&hand_box, &object_box})
    for (const float v : crop_box_features(*box, b.image_size)) b.crop_boxes.push_back(v);
}

Batch Reader::make_batch(const std::vector<std::size_t>& items, int epoch) const {
  Batch b;
  b.size = static_cast<int>(items.size());
  b.image_size = image_size_;
  b.crop_size = crop_size_;
  for (std::size_t item : items) {
    const nlohmann::json& r = records_[item];
    const fs::path& shard = shard_of_[item];
    const auto& files = r.at("files");
    cv::Mat x = read_colour(shard / files.at("x").get<std::string>());
    cv::Mat object_only = read_colour(shard / files.at("object_only").get<std::string>());
    cv::Mat hand_crop, object_crop;
    cv::Rect hand_box = json_box(r.at("crop_hand")), object_box = json_box(r.at("crop_object"));
    if (options_.augment) {
      core::Rng rng = core::Rng(options_.seed)
                          .derive("aug/" + std::to_string(epoch) + "/" +
                                  std::to_string(r.at("index").get<int>()));
      const double j = options_.colour_jitter;
      const double br = rng.uniform(1 - j, 1 + j), co = rng.uniform(1 - j, 1 + j),
                   sa = rng.uniform(1 - j, 1 + j);
      jitter_colour(x, br, co, sa, false);
      jitter_colour(object_only, br, co, sa, true);
      auto jittered = [&](const cv::Rect& c) {
        const double side = c.width * (1 + rng.uniform(-options_.box_jitter, options_.box_jitter));
        const double cx =
            c.x + c.width / 2.0 + rng.uniform(-options_.box_jitter, options_.box_jitter) * c.width;
        const double cy = c.y + c.height / 2.0 +
                          rng.uniform(-options_.box_jitter, options_.box_jitter) * c.height;
        return cv::Rect(static_cast<int>(cx - side / 2), static_cast<int>(cy - side / 2),
                        static_cast<int>(side), static_cast<int>(side));
      };
      hand_box = jittered(hand_box);
      object_box = jittered(object_box);
      hand_crop = square_crop(x, hand_box, crop_size_);
      object_crop = square_crop(object_only, object_box, crop_size_);
    } else {
      hand_crop = read_colour(shard / files.at("hand_crop").get<std::string>());
      object_crop = read_colour(shard / files.at("object_crop").get<std::string>());
    }
    append_images(b, x, hand_crop, object_only, object_crop, hand_box, object_box);
    append_numbers(r.at("p_H"), b.p_hand);
    append_numbers(r.at("W_H"), b.w_hand);
    append_numbers(r.at("beta"), b.beta);
    append_numbers(r.at("keypoints_3d"), b.keypoints);
    append_numbers(r.at("p_O"), b.p_object);
    append_numbers(r.at("W_O"), b.w_object);
    b.category.push_back(r.at("category").get<std::string>());
    b.mesh_id.push_back(r.at("mesh_id").get<std::string>());
    b.index.push_back(r.at("index").get<int>());
  }
  return b;
}

}  // namespace tograsp::dataset
