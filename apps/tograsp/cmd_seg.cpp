// tograsp seg: the hand / object segmentation network that pre-processes activity images.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/nets/seg.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// Class colours (BGR): background white, hand orange, one per category (bottle, knife, spoon),
// the same lighter for their tip classes, grey beyond.
cv::Vec3b class_colour(int c) {
  static const cv::Vec3b colours[] = {{255, 255, 255}, {40, 140, 255},  {200, 90, 30},
                                      {60, 170, 60},   {170, 60, 170},  {250, 190, 130},
                                      {160, 230, 160}, {235, 160, 235}, {128, 128, 128}};
  return colours[std::min<int>(c, std::size(colours) - 1)];
}

cv::Mat label_picture(const cv::Mat& labels) {
  cv::Mat out(labels.size(), CV_8UC3);
  for (int i = 0; i < labels.rows * labels.cols; ++i)
    out.at<cv::Vec3b>(i / labels.cols, i % labels.cols) = class_colour(labels.ptr<uint8_t>()[i]);
  return out;
}

// Rows of image | predicted classes | true classes for the first `count` samples of `split`.
cv::Mat examples(const nets::SegModel& model, const fs::path& data, const std::string& split,
                 int count) {
  std::vector<cv::Mat> tiles;
  const auto& classes = model.classes();
  for (const auto& r : dataset::read_samples(data)) {
    if (static_cast<int>(tiles.size()) >= 3 * count) break;
    if (r.value("split", "") != split || !r.contains("files")) continue;
    const fs::path shard = r.at("shard_dir").get<std::string>();
    const cv::Mat x = cv::imread((shard / r["files"]["x"].get<std::string>()).string());
    const cv::Mat mask =
        cv::imread((shard / r["files"]["mask"].get<std::string>()).string(), cv::IMREAD_GRAYSCALE);
    if (x.empty() || mask.empty() || x.rows != x.cols) continue;
    const cv::Mat pred = model.labels(x);
    const cv::Mat truth = nets::seg_truth(mask, r.value("category", ""), classes);
    for (cv::Mat m : {x, label_picture(pred), label_picture(truth)}) {
      cv::resize(m, m, cv::Size(128, 128), 0, 0, cv::INTER_NEAREST);
      tiles.push_back(m);
    }
  }
  return core::tile_grid(tiles, 6);
}

}  // namespace

void add_seg_commands(CLI::App& app, Context& ctx) {
  CLI::App* seg = app.add_subcommand(
      "seg", "The hand / object segmentation network (the pre-processing of mining)");
  seg->require_subcommand(1);
  static nets::SegTrainOptions t;
  auto* tr = seg->add_subcommand("train", "Train on a synthetic dataset's images and masks");
  tr->add_option("--data", t.data, "Dataset directory (from 'synth generate')")->required();
  tr->add_option("--out", t.out, "Model directory")->required();
  tr->add_option("--epochs", t.epochs, "Epochs");
  tr->add_option("--batch", t.batch_size, "Batch size")->check(CLI::Range(1, 4096));
  tr->add_option("--lr", t.learning_rate, "Adam learning rate");
  tr->add_option("--size", t.input_size, "Network input side, pixels (multiple of 16)");
  tr->add_option("--width", t.width, "Channels of the first level");
  tr->add_option("--limit", t.limit, "At most this many training samples (0: all)");
  tr->add_flag("--resume", t.resume, "Continue from the last checkpoint in --out");
  static bool no_augment = false;
  tr->add_flag("--no-augment", no_augment, "No colour jitter or flips");
  add_dist_options(tr, t.dist);
  tr->callback([&ctx, tr] {
    ctx.action = [&ctx, tr] {
      t.seed = ctx.seed;
      t.augment = !no_augment;
      resolve_dist(*tr, t.dist);
      const auto s = nets::train_seg(t);
      if (t.dist.rank != 0) return;  // rank 0 writes
      ctx.save_settings(*tr, t.out / "settings.json");
      spdlog::info("{} epochs, last train loss {:.4f}, validation {}, {:.1f} samples/s",
                   s.epochs_run, s.last_train_loss, loss_text(s.last_val_loss),
                   s.samples_per_second);
    };
  });

  static std::string model, data, split = "test", out;
  static int limit = 0;
  auto* ev = seg->add_subcommand("eval", "Pixel IoU per class and category accuracy");
  ev->add_option("--model", model, "Model directory")->required();
  ev->add_option("--data", data, "Dataset directory")->required();
  ev->add_option("--split", split, "Split to evaluate");
  ev->add_option("--limit", limit, "At most this many samples (0: all)");
  ev->add_option("--out", out, "Output directory (eval.md, eval.json, examples.png)")->required();
  ev->callback([&ctx, ev] {
    ctx.action = [&ctx, ev] {
      const nets::SegModel m(model);
      const auto metrics = nets::evaluate_seg(m, data, split, limit);
      std::string md = fmt::format(
          "Segmentation `{}` on `{}`, split `{}` ({} images, {}x{} labels):\n\n| class | IoU |\n"
          "|---|---|\n",
          model, data, split, metrics.images, m.input_size(), m.input_size());
      for (const auto& [name, iou] : metrics.iou) md += fmt::format("| {} | {:.3f} |\n", name, iou);
      md += fmt::format(
          "\nCategory accuracy (majority of object pixels): {:.3f}\n"
          "End accuracy (object pixels on the right half: tip or not): {:.3f}\n",
          metrics.category_accuracy, metrics.end_accuracy);
      const nlohmann::json j = {{"model", model},
                                {"data", data},
                                {"split", split},
                                {"images", metrics.images},
                                {"iou", metrics.iou},
                                {"category_accuracy", metrics.category_accuracy},
                                {"end_accuracy", metrics.end_accuracy}};
      core::make_directories(out);
      core::write_file_atomic(fs::path(out) / "eval.md", md);
      core::write_file_atomic(fs::path(out) / "eval.json", j.dump(1) + "\n");
      core::write_png(fs::path(out) / "examples.png", examples(m, data, split, 8));
      ctx.save_settings(*ev, fs::path(out) / "settings-eval.json");
      std::cout << md;
    };
  });
}

}  // namespace tograsp::cli
