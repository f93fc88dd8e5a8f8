#include "tograsp/nets/seg.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <chrono>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/objects/category.hpp"

#include "checkpoint.hpp"
#include "distributed.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
namespace nn = torch::nn;
using core::InputError;

namespace {

constexpr int kSegFormat = 1;

nn::Sequential conv_block(int in, int out, int stride) {
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1)),
                        nn::BatchNorm2d(out), nn::ReLU(),
                        nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1)), nn::BatchNorm2d(out),
                        nn::ReLU());
}

// A U-Net at half the input resolution: a strided stem, three strided levels down, three up
// with skip connections, logits upsampled bilinearly to the input size. Half resolution keeps
// a training step cheap on a CPU; boxes and masks need no finer labels.
struct SegNetImpl : nn::Module {
  SegNetImpl(int width, int classes) {
    const int w1 = width, w2 = 2 * width, w3 = 4 * width;
    stem = register_module("stem", conv_block(3, w1, 2));
    down1 = register_module("down1", conv_block(w1, w2, 2));
    down2 = register_module("down2", conv_block(w2, w3, 2));
    down3 = register_module("down3", conv_block(w3, w3, 2));
    up2 = register_module("up2", conv_block(w3 + w3, w3, 1));
    up1 = register_module("up1", conv_block(w3 + w2, w2, 1));
    up0 = register_module("up0", conv_block(w2 + w1, w1, 1));
    head = register_module("head", nn::Conv2d(nn::Conv2dOptions(w1, classes, 1)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    namespace F = torch::nn::functional;
    auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
      return F::interpolate(t, F::InterpolateFuncOptions()
                                   .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                   .mode(torch::kBilinear)
                                   .align_corners(false));
    };
    const auto a = stem->forward(x), b = down1->forward(a), c = down2->forward(b),
               d = down3->forward(c);
    auto y = up2->forward(torch::cat({up(d, c), c}, 1));
    y = up1->forward(torch::cat({up(y, b), b}, 1));
    y = up0->forward(torch::cat({up(y, a), a}, 1));
    return up(head->forward(y), x);
  }
  nn::Sequential stem{nullptr}, down1{nullptr}, down2{nullptr}, down3{nullptr}, up2{nullptr},
      up1{nullptr}, up0{nullptr};
  nn::Conv2d head{nullptr};
};
TORCH_MODULE(SegNet);

// Images (N x 3 x S x S, uint8 RGB) and class maps (N x S x S, int64) of a dataset split.
struct SegData {
  torch::Tensor x, y;
  std::vector<int> category;  // class index of each image's object, -1 if none is visible
};

SegData load_split(const fs::path& data, const std::string& split, int size, int limit,
                   const std::vector<std::string>& classes) {
  std::vector<nlohmann::json> records;
  for (auto& r : dataset::read_samples(data)) {
    if (r.value("split", "") != split || !r.contains("files") || !r["files"].contains("mask"))
      continue;
    records.push_back(std::move(r));
    if (limit > 0 && static_cast<int>(records.size()) >= limit) break;
  }
  if (records.empty())
    throw InputError(data.string(), "split '" + split + "'", "samples with masks");
  const int64_t n = static_cast<int64_t>(records.size());
  SegData d{torch::empty({n, 3, size, size}, torch::kUInt8),
            torch::empty({n, size, size}, torch::kLong), std::vector<int>(n, -1)};
  core::parallel_for(records.size(), [&](std::size_t i) {
    const auto& r = records[i];
    const fs::path shard = r.at("shard_dir").get<std::string>();
    auto read = [&](const char* key, int flags) {
      return core::read_image(shard / r.at("files").at(key).get<std::string>(), flags);
    };
    cv::Mat x, mask;
    cv::resize(read("x", cv::IMREAD_COLOR), x, cv::Size(size, size), 0, 0, cv::INTER_AREA);
    cv::resize(read("mask", cv::IMREAD_GRAYSCALE), mask, cv::Size(size, size), 0, 0,
               cv::INTER_NEAREST);
    cv::cvtColor(x, x, cv::COLOR_BGR2RGB);
    const cv::Mat truth = seg_truth(mask, r.value("category", ""), classes);
    auto* xp = d.x[static_cast<int64_t>(i)].data_ptr<uint8_t>();
    auto* yp = d.y[static_cast<int64_t>(i)].data_ptr<int64_t>();
    const int plane = size * size;
    for (int p = 0; p < plane; ++p) {
      for (int c = 0; c < 3; ++c) xp[c * plane + p] = x.data[3 * p + c];
      yp[p] = truth.data[p];
    }
    const int category = class_index(classes, r.value("category", ""));
    if (category >= 0 && cv::countNonZero(truth > 1) > 0) d.category[i] = category;
  });
  return d;
}

torch::Tensor normalise(const torch::Tensor& x_uint8) {
  return (x_uint8.to(torch::kFloat32) / 255.0 - 0.5) / 0.5;
}

nlohmann::json seg_meta(int input_size, int width, const std::vector<std::string>& classes,
                        int epoch) {
  return {{"format", kSegFormat},
          {"network", "seg"},
          {"options", {{"input_size", input_size}, {"width", width}}},
          {"classes", classes},
          {"epoch", epoch}};
}

nlohmann::json read_seg_meta(const fs::path& file) {
  return read_checkpoint_meta(file, "seg", kSegFormat, "segmentation");
}

void load_weights(const fs::path& file, SegNet& net) {
  try {
    torch::load(net, file.string());
  } catch (const c10::Error&) {
    throw InputError(file.string(), "weights", "weights that fit the segmentation network");
  }
}

}  // namespace

std::vector<std::string> seg_classes(const std::vector<std::string>& categories) {
  std::vector<std::string> c = {"background", "hand"};
  c.insert(c.end(), categories.begin(), categories.end());
  for (const auto& k : categories) c.push_back(tip_class(k));
  return c;
}

std::string tip_class(const std::string& category) {
  return category + "/tip";
}

int class_index(const std::vector<std::string>& classes, const std::string& name) {
  const auto it = std::find(classes.begin(), classes.end(), name);
  return it == classes.end() ? -1 : static_cast<int>(it - classes.begin());
}

cv::Mat seg_truth(const cv::Mat& mask, const std::string& category,
                  const std::vector<std::string>& classes) {
  const int object = std::max(0, class_index(classes, category)),
            tip = class_index(classes, tip_class(category));
  cv::Mat out(mask.size(), CV_8U, cv::Scalar(0));
  out.setTo(1, mask == dataset::kMaskHand);
  out.setTo(object, mask == dataset::kMaskObject);
  out.setTo(tip >= 0 ? tip : object, mask == dataset::kMaskObjectTip);
  return out;
}

SegTrainSummary train_seg(const SegTrainOptions& o) {
  if (o.epochs < 1) throw InputError("--epochs", std::to_string(o.epochs), "at least 1");
  if (o.input_size < 32 || o.input_size % 16)
    throw InputError("--size", std::to_string(o.input_size), "a multiple of 16, at least 32");
  if (o.width < 4 || o.width > 64)
    throw InputError("--width", std::to_string(o.width), "4 to 64 channels");
  if (!(o.learning_rate > 0))
    throw InputError("--lr", std::to_string(o.learning_rate), "a positive rate");
  dataset::read_manifest(o.data);
  const auto categories = objects::CategoryRegistry::builtin().names();
  const auto classes = seg_classes(categories);
  const fs::path ckpt = o.out / "seg.pt", opt_file = o.out / "seg.optimizer.pt",
                 log_file = o.out / "metrics.jsonl";
  o.dist.check();
  SegNet net = seeded<SegNet>(o.seed, o.width, static_cast<int>(classes.size()));
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  TrainingStart at = start_training(ckpt, opt_file, log_file, o.resume, adam, [&] {
    const auto meta = read_seg_meta(ckpt);
    if (meta.at("options") != seg_meta(o.input_size, o.width, classes, 0).at("options") ||
        meta.at("classes") != nlohmann::json(classes)) {
      throw InputError(ckpt.string() + ".json", "options",
                       "the options and classes of this run: " +
                           seg_meta(o.input_size, o.width, classes, 0).dump());
    }
    load_weights(ckpt, net);
    return meta.at("epoch").get<int>();
  });
  if (o.dist.rank == 0) core::make_directories(o.out);
  const SegData train = load_split(o.data, "train", o.input_size, o.limit, classes);
  if (!(train.y >= static_cast<int64_t>(2 + categories.size())).any().item<bool>())
    throw InputError(o.data.string(), "masks",
                     "tip labels (mask value 3), which datasets made before them lack: generate "
                     "it again");
  std::optional<SegData> val;
  try {
    val = load_split(o.data, "val", o.input_size, o.limit > 0 ? o.limit / 4 + 1 : 0, classes);
  } catch (const InputError&) {
    spdlog::warn("{}: no validation samples: no validation loss", o.data.string());
  }
  spdlog::info("seg train: {} training images at {}x{}", train.x.size(0), o.input_size,
               o.input_size);
  // Background covers most pixels; hand and object pixels count twice as much.
  auto weights = torch::full({static_cast<int64_t>(classes.size())}, 2.0f);
  weights[0] = 1.0f;
  const auto loss_of = [&](const torch::Tensor& logits, const torch::Tensor& y) {
    return torch::nn::functional::cross_entropy(
        logits, y, torch::nn::functional::CrossEntropyFuncOptions().weight(weights));
  };
  DataParallel parallel(o.dist, net->parameters(), adam);
  SegTrainSummary summary;
  double seconds = 0;
  std::size_t samples = 0;
  const int64_t n = train.x.size(0), bs = o.batch_size;
  for (int epoch = at.epoch; epoch < o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    net->train();
    seed_epoch(o.seed, "seg", epoch, o.dist.rank);
    // The epoch's order and augmentation from its own generator, the same on every rank.
    auto gen = at::make_generator<at::CPUGeneratorImpl>(
        core::stable_hash("seg/epoch/" + std::to_string(epoch)) ^ o.seed);
    const auto order = torch::randperm(n, gen, torch::kLong);
    double sum = 0;
    int batches = 0;
    for (int64_t first = 0; first < n; first += bs) {
      const auto idx = order.slice(0, first, std::min(n, first + bs));
      const int64_t b = idx.size(0);
      auto x = normalise(train.x.index_select(0, idx));
      auto y = train.y.index_select(0, idx);
      if (o.augment) {
        const auto contrast = torch::empty({b, 1, 1, 1}).uniform_(0.8, 1.2, gen);
        const auto brightness = torch::empty({b, 1, 1, 1}).uniform_(-0.2, 0.2, gen);
        const auto tint = torch::empty({b, 3, 1, 1}).uniform_(-0.1, 0.1, gen);
        x = (x * contrast + brightness + tint).clamp(-1, 1);
        if (torch::rand({1}, gen).item<float>() < 0.5f) x = x.flip({3}), y = y.flip({2});
      }
      sum += parallel.batch_step(static_cast<std::size_t>(b), [&](std::size_t lo, std::size_t hi) {
        const auto rows = [&](const torch::Tensor& t) {
          return t.slice(0, static_cast<int64_t>(lo), static_cast<int64_t>(hi));
        };
        return loss_of(net->forward(rows(x)), rows(y));
      });
      ++batches;
      samples += static_cast<std::size_t>(b);
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double train_loss = sum / std::max(1, batches);
    summary.epochs_run++;
    summary.last_train_loss = train_loss;
    if (!parallel.lead()) continue;                              // rank 0 validates and writes
    double val_loss = std::numeric_limits<double>::quiet_NaN();  // no validation data
    if (val) {
      torch::NoGradGuard no_grad;
      net->eval();
      double vs = 0;
      int vb = 0;
      for (int64_t first = 0; first < val->x.size(0); first += bs, ++vb) {
        const int64_t last = std::min(val->x.size(0), first + bs);
        vs += loss_of(net->forward(normalise(val->x.slice(0, first, last))),
                      val->y.slice(0, first, last))
                  .item<double>();
      }
      val_loss = vs / std::max(1, vb);
    }
    end_epoch(o.out, ckpt, opt_file, seg_meta(o.input_size, o.width, classes, epoch), epoch,
              train_loss, val_loss, at.log, at.train, at.val, torch_bytes(net), torch_bytes(adam));
    summary.last_val_loss = val_loss;
  }
  summary.samples_per_second = seconds > 0 ? samples / seconds : 0;
  return summary;
}

struct SegModel::Impl {
  SegNet net{nullptr};
  std::vector<std::string> classes;
  int input_size = 0;
};

SegModel::SegModel(const fs::path& model) : impl_(std::make_unique<Impl>()) {
  const fs::path file = model / "seg.pt";
  if (!fs::exists(file))
    throw InputError(file.string(), "", std::string("a segmentation checkpoint") + kModelHint);
  const auto meta = read_seg_meta(file);
  try {
    impl_->classes = meta.at("classes").get<std::vector<std::string>>();
    impl_->input_size = meta.at("options").at("input_size").get<int>();
    impl_->net =
        SegNet(meta.at("options").at("width").get<int>(), static_cast<int>(impl_->classes.size()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ".json", "options/classes", e.what());
  }
  load_weights(file, impl_->net);
  impl_->net->eval();
}

SegModel::~SegModel() = default;

const std::vector<std::string>& SegModel::classes() const {
  return impl_->classes;
}

int SegModel::input_size() const {
  return impl_->input_size;
}

namespace {

// Class logits (C x S x S) of a square BGR image.
torch::Tensor seg_logits(SegNet& net, int s, const cv::Mat& bgr) {
  if (bgr.empty() || bgr.rows != bgr.cols || bgr.type() != CV_8UC3)
    throw InputError("segmentation input", "image", "a non-empty square 8-bit BGR image");
  cv::Mat rgb;
  cv::resize(bgr, rgb, cv::Size(s, s), 0, 0, cv::INTER_AREA);
  cv::cvtColor(rgb, rgb, cv::COLOR_BGR2RGB);
  const auto x = torch::from_blob(rgb.data, {1, s, s, 3}, torch::kUInt8).permute({0, 3, 1, 2});
  torch::NoGradGuard no_grad;
  return net->forward(normalise(x.contiguous()))[0];
}

}  // namespace

std::vector<cv::Mat> SegModel::probabilities(const cv::Mat& bgr) const {
  const int s = impl_->input_size;
  const auto p = torch::softmax(seg_logits(impl_->net, s, bgr), 0).contiguous();
  std::vector<cv::Mat> planes;
  for (int64_t c = 0; c < p.size(0); ++c)
    planes.push_back(cv::Mat(s, s, CV_32F, p[c].data_ptr<float>()).clone());
  return planes;
}

cv::Mat SegModel::labels(const cv::Mat& bgr) const {
  const int s = impl_->input_size;
  const auto l = seg_logits(impl_->net, s, bgr).argmax(0).to(torch::kUInt8).contiguous();
  return cv::Mat(s, s, CV_8U, l.data_ptr<uint8_t>()).clone();
}

SegMetrics evaluate_seg(const SegModel& model, const fs::path& data, const std::string& split,
                        int limit) {
  const auto& classes = model.classes();
  const int k = static_cast<int>(classes.size()), s = model.input_size();
  const SegData d = load_split(data, split, s, limit, classes);
  std::vector<int64_t> inter(k + 1, 0), uni(k + 1, 0);
  // Each class's category (a tip class votes for its category) and whether it is a tip class.
  std::vector<int> category_of(k);
  std::vector<bool> tip(k, false);
  std::iota(category_of.begin(), category_of.end(), 0);
  for (int b = 2; b < k; ++b) {
    const int t = class_index(classes, tip_class(classes[b]));
    if (t >= 0) category_of[t] = b, tip[t] = true;
  }
  const bool has_tips = std::count(tip.begin(), tip.end(), true) > 0;
  SegMetrics m;
  int votes_right = 0, voted = 0;
  int64_t both_object = 0, end_right = 0;
  for (int64_t i = 0; i < d.x.size(0); ++i) {
    const auto xi = d.x[i].permute({1, 2, 0}).contiguous();
    cv::Mat rgb(s, s, CV_8UC3, xi.data_ptr<uint8_t>()), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    const cv::Mat labels = model.labels(bgr);
    const auto* truth = d.y[i].data_ptr<int64_t>();
    std::vector<double> vote(k, 0);
    for (int p = 0; p < s * s; ++p) {
      const int best = labels.data[p];
      const int t = static_cast<int>(truth[p]);
      for (int c = 0; c < k; ++c) {
        inter[c] += best == c && t == c;
        uni[c] += best == c || t == c;
      }
      inter[k] += best > 1 && t > 1;  // any object class
      uni[k] += best > 1 || t > 1;
      if (best > 1) vote[category_of[best]] += 1;
      if (best > 1 && t > 1) ++both_object, end_right += tip[best] == tip[t];
    }
    if (d.category[i] > 1) {
      ++voted;
      votes_right += std::max_element(vote.begin(), vote.end()) - vote.begin() == d.category[i];
    }
  }
  m.images = static_cast<int>(d.x.size(0));
  for (int c = 0; c <= k; ++c)
    m.iou[c < k ? classes[c] : "object"] = uni[c] ? static_cast<double>(inter[c]) / uni[c] : 0;
  m.category_accuracy = voted ? static_cast<double>(votes_right) / voted : 0;
  m.end_accuracy = has_tips && both_object ? static_cast<double>(end_right) / both_object : 0;
  return m;
}

}  // namespace tograsp::nets
