// tograsp togt | togs: the task-suitability and stability networks.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <iostream>
#include <map>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/nets/tog_data.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

std::vector<std::pair<std::string, std::vector<std::string>>> category_tasks(
    const objects::CategoryRegistry& reg) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& c : reg.all()) out.push_back({c.name, c.tasks});
  return out;
}

// TOG-T data of a split: ground-truth task grasps (--grasps, default <lib>/grasps) or mined.
nets::TaskGrasps task_grasps(const TogArgs& a, const objects::Library& lib,
                             const objects::CategoryRegistry& reg) {
  return !a.mined.empty()
             ? nets::mined_task_grasps(lib, a.mined, reg)
             : nets::planned_task_grasps(
                   lib, a.grasps.empty() ? lib.dir() / "grasps" : fs::path(a.grasps), reg);
}

nets::TogData task_split(const TogArgs& a, const nets::TaskGrasps& grasps,
                         const objects::Library& lib, const objects::CategoryRegistry& reg,
                         const std::string& split) {
  core::Rng rng = core::Rng(a.train.seed).derive("togt/" + split);
  return nets::task_data(lib, grasps, split, reg, nets::all_tasks(reg), a.random, rng);
}

// The samples of `d` of one category and (TOG-T) one task, as their own data set.
nets::TogData subset(const nets::TogData& d, const std::string& category, int task) {
  nets::TogData s;
  s.grids = d.grids, s.objects = d.objects, s.categories = d.categories;
  for (const auto& x : d.samples)
    if ((category.empty() || d.categories[x.object] == category) && (task < 0 || x.task == task))
      s.samples.push_back(x);
  return s;
}

std::string metrics_row(const std::string& a, const std::string& b, const nets::TogMetrics& m) {
  return fmt::format(
      "| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {} | {:.0f} % | {:.0f} % |\n", a, b,
      m.samples, m.positives, m.accuracy, m.average_precision, m.auc, m.groups,
      100.0 * m.groups_with_positive / std::max(1, m.groups),
      100.0 * m.top_positive / std::max(1, m.groups));
}

// A reliability diagram per row of `rows` (name, metrics): predicted probability (x) against
// the mean label (y) of each bin, a dot whose area follows the bin's count, on the diagonal
// when calibrated.
cv::Mat reliability_picture(const std::vector<std::pair<std::string, nets::TogMetrics>>& rows) {
  constexpr int kSide = 240, kPad = 30;
  std::vector<cv::Mat> tiles;
  for (const auto& [name, m] : rows) {
    cv::Mat t(kSide + 2 * kPad, kSide + 2 * kPad, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto at = [&](double x, double y) {
      return cv::Point(kPad + static_cast<int>(x * kSide),
                       kPad + static_cast<int>((1 - y) * kSide));
    };
    cv::rectangle(t, at(0, 1), at(1, 0), cv::Scalar(0, 0, 0), 1);
    cv::line(t, at(0, 0), at(1, 1), cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
    int most = 1;
    for (const auto& b : m.reliability) most = std::max(most, b.n);
    for (const auto& b : m.reliability) {
      if (!b.n) continue;
      const int r = 2 + static_cast<int>(10 * std::sqrt(static_cast<double>(b.n) / most));
      cv::circle(t, at(b.predicted, b.observed), r, cv::Scalar(200, 90, 30), cv::FILLED,
                 cv::LINE_AA);
    }
    cv::putText(t, name + fmt::format("  (n {}, AUC {:.2f})", m.samples, m.auc),
                cv::Point(kPad, kPad - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    cv::putText(t, "predicted", cv::Point(kPad + kSide / 2 - 30, kSide + 2 * kPad - 8),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(t, "held", cv::Point(2, kPad + kSide / 2), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    tiles.push_back(t);
  }
  cv::Mat out;
  cv::hconcat(tiles, out);
  return out;
}

// The reliability table: per row, each non-empty bin as "predicted → observed (n)", and the
// precision at the threshold.
std::string reliability_markdown(
    const std::vector<std::pair<std::string, nets::TogMetrics>>& rows) {
  std::string md =
      "\nCalibration (the probability made one of the labels' balance, in 10 bins: mean "
      "predicted → mean label (samples)), and the mean label of the samples the robot side "
      "accepts (output >= 0.5):\n\n| category | bins | accepted | their mean label |\n"
      "|---|---|---|---|\n";
  for (const auto& [name, m] : rows) {
    std::string bins;
    for (const auto& b : m.reliability)
      if (b.n)
        bins += fmt::format("{}{:.2f} → {:.2f} ({})", bins.empty() ? "" : ", ", b.predicted,
                            b.observed, b.n);
    md += fmt::format("| {} | {} | {} | {} |\n", name, bins, m.above_threshold,
                      m.above_threshold ? fmt::format("{:.0f} %", 100 * m.precision) : "–");
  }
  return md;
}

}  // namespace

void tog_train(const CLI::App& cmd, const Context& ctx, TogArgs a, nets::TogKind kind) {
  const auto reg = ctx.categories();
  const auto lib = objects::Library::open(a.lib);
  a.train.out = a.out;
  a.train.seed = ctx.seed;
  const bool task = kind == nets::TogKind::kTask;
  if (task && !a.grasps.empty() && !a.mined.empty())
    throw InputError("togt train", "--grasps, --mined", "one of them");
  // Mined grasps lie on retrieved meshes: those of train-split meshes are trained on; the
  // validation is against the ground-truth task grasps of the val split, whatever the training.
  nets::TaskGrasps grasps;
  if (task) {
    grasps = task_grasps(a, lib, reg);
    core::Rng cap_rng = core::Rng(a.train.seed).derive("togt/cap");
    nets::cap_task_grasps(grasps, a.max_per_object, cap_rng);
  }
  const auto gripper = grasp::Gripper::load(a.gripper);
  if (!task) a.train.gripper = gripper.to_json();
  if (a.local_crop) a.train.local_crop = gripper;
  nets::TogData views;
  if (!task && a.views) {
    views = nets::view_stability_data(lib, "train", gripper);
    spdlog::info("togs train: {} view labels on {} views", views.samples.size(),
                 views.grids.size());
  }
  auto data =
      task ? task_split(a, grasps, lib, reg, "train") : nets::stability_data(lib, "train", gripper);
  nets::append(data, views);
  std::optional<nets::TogData> val;
  try {
    TogArgs truth = a;
    truth.mined.clear();
    val = !task             ? nets::stability_data(lib, "val", gripper)
          : a.mined.empty() ? task_split(a, grasps, lib, reg, "val")
                            : task_split(truth, task_grasps(truth, lib, reg), lib, reg, "val");
  } catch (const InputError&) {
    spdlog::warn(
        "{}: no validation data (val-split {}); the validation loss below is the "
        "training loss",
        a.lib, task ? "task grasps: grasps plan --task T --split val" : "stability labels");
  }
  spdlog::info("{} train: {} samples on {} objects", task ? "togt" : "togs", data.samples.size(),
               data.grids.size());
  const auto s = nets::train_tog(kind, data, val ? &*val : nullptr,
                                 task ? nets::all_tasks(reg) : std::vector<std::string>{},
                                 category_tasks(reg), a.train);
  if (a.train.dist.rank != 0) {  // rank 0 writes and validates
    spdlog::info("rank {} of {}: {} epochs, last train loss {:.4f}, {:.0f} samples/s",
                 a.train.dist.rank, a.train.dist.world, s.epochs_run, s.last_train_loss,
                 s.samples_per_second);
    return;
  }
  ctx.save_settings(cmd, fs::path(a.out) / "settings.json");
  spdlog::info("{} epochs, last train loss {:.4f}, validation {}, {:.0f} samples/s", s.epochs_run,
               s.last_train_loss, loss_text(s.last_val_loss), s.samples_per_second);
}

std::string tog_eval(const CLI::App& cmd, const Context& ctx, const TogArgs& a,
                     nets::TogKind kind) {
  const auto reg = ctx.categories();
  const auto lib = objects::Library::open(a.lib);
  const nets::TogModel model(a.model);
  if (model.kind() != kind)
    throw InputError(a.model, "kind",
                     kind == nets::TogKind::kTask ? "a TOG-T model" : "a TOG-S model");
  const bool task = kind == nets::TogKind::kTask;
  // Evaluation is against the ground-truth task grasps, whatever the model was trained on.
  TogArgs truth = a;
  truth.mined.clear();
  // TOG-S against the labels of its own gripper.
  const auto gripper = grasp::Gripper::load(a.gripper);
  if (!task) gripper.check_same(model.gripper(), a.model);
  const auto data = task      ? task_split(truth, task_grasps(truth, lib, reg), lib, reg, a.split)
                    : a.views ? nets::view_stability_data(lib, a.split, gripper)
                              : nets::stability_data(lib, a.split, gripper);
  std::string md = fmt::format(
      "{} `{}` on the `{}` split of `{}` ({} {}):\n\n| category | task | samples | positives "
      "| accuracy | AP | AUC | grids | with a positive | best-scored positive |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n",
      task ? "TOG-T" : "TOG-S", a.model, a.split, a.lib, data.grids.size(),
      a.views ? "views" : "objects");
  nlohmann::json j = nlohmann::json::array();
  std::vector<std::pair<std::string, nets::TogMetrics>> calibration;
  auto add = [&](const std::string& c, const std::string& t, const nets::TogData& d) {
    if (d.samples.empty()) return;
    const auto m = nets::evaluate_tog(model, d);
    md += metrics_row(c.empty() ? "all" : c, t.empty() ? "all" : t, m);
    if (!task) calibration.push_back({c.empty() ? "all" : c, m});
    j.push_back({{"category", c.empty() ? "all" : c},
                 {"task", t.empty() ? "all" : t},
                 {"samples", m.samples},
                 {"accuracy", m.accuracy},
                 {"average_precision", m.average_precision},
                 {"auc", m.auc},
                 {"grids", m.groups},
                 {"grids_with_positive", m.groups_with_positive},
                 {"best_scored_positive", m.top_positive}});
  };
  for (const auto& c : reg.all()) {
    if (!task) {
      add(c.name, "", subset(data, c.name, -1));
      continue;
    }
    for (const auto& t : c.tasks) add(c.name, t, subset(data, c.name, model.task_index(c.name, t)));
  }
  add("", "", data);
  if (!task) md += reliability_markdown(calibration);
  core::make_directories(a.out);
  if (!task) core::write_png(fs::path(a.out) / "reliability.png", reliability_picture(calibration));
  core::write_file_atomic(fs::path(a.out) / "eval.md", md);
  core::write_file_atomic(fs::path(a.out) / "eval.json", j.dump(1) + "\n");
  ctx.save_settings(cmd, fs::path(a.out) / "settings-eval.json");
  return md;
}

namespace {

void add_tog(CLI::App& app, Context& ctx, const std::string& name, nets::TogKind kind) {
  const bool task = kind == nets::TogKind::kTask;
  CLI::App* top =
      app.add_subcommand(name, task ? "TOG-T: does a grasp suit a task (voxels + g + task)"
                                    : "TOG-S: is a gripper grasp stable (voxels + g)");
  top->require_subcommand(1);
  static std::map<std::string, TogArgs> args;
  TogArgs& a = args[name];
  auto* tr = top->add_subcommand("train", "Train on the library's train split");
  tr->add_option("--lib", a.lib, "Mesh library")->required();
  tr->add_option("--out", a.out, "Model directory")->required();
  if (task) {
    tr->add_option("--grasps", a.grasps,
                   "Ground-truth task grasps: <dir>/<task>/<category>/<id>.jsonl (default "
                   "<lib>/grasps)");
    tr->add_option("--mined", a.mined, "A 'tograsp mine' output to train on instead");
    tr->add_option("--random", a.random, "Random negatives per object and task");
    tr->add_option("--max-per-object", a.max_per_object,
                   "Task grasps kept per object and task, a random subset (0: all; mined grasps "
                   "pile up on typical retrieved meshes)")
        ->check(non_negative_number());
  }
  tr->add_option("--epochs", a.train.epochs, "Epochs");
  tr->add_option("--batch", a.train.batch_size, "Batch size (grasps)")->check(CLI::Range(1, 4096));
  tr->add_option("--grasps-per-object", a.train.grasps_per_object,
                 "Grasps of one object per batch that share its grid encoding")
      ->check(CLI::Range(1, 4096));
  tr->add_option("--lr", a.train.learning_rate, "Adam learning rate");
  tr->add_option("--voxel-dropout", a.train.voxel_dropout,
                 "Share of occupied voxels removed per training sample");
  tr->add_flag("--resume", a.train.resume, "Continue from the last checkpoint in --out");
  static std::map<std::string, bool> unbalanced, sizeless;
  tr->add_flag("--no-size", sizeless[name],
               "Ablation: the network does not see the grid's metric side (the object's size)");
  tr->add_flag("--no-balance", unbalanced[name],
               "Plain cross-entropy (default: positives weighted by negatives / positives)");
  add_dist_options(tr, a.train.dist);
  if (!task) {
    add_gripper_option(tr, a.gripper);
    tr->add_flag("--views", a.views,
                 "Train on the view labels of 'stability views' too (what the robot side sees)");
    tr->add_flag("--local-crop", a.local_crop,
                 "Also read the grid between the gripper's fingers, where each grasp is");
  }
  tr->callback([&ctx, tr, &a, kind, name] {
    ctx.action = [&ctx, tr, &a, kind, name] {
      a.train.balance = !unbalanced[name];
      a.train.size_input = !sizeless[name];
      resolve_dist(*tr, a.train.dist);
      tog_train(*tr, ctx, a, kind);
    };
  });
  auto* ev = top->add_subcommand("eval", "Accuracy, AP and AUC on held-out objects");
  ev->add_option("--model", a.model, "Model directory")->required();
  ev->add_option("--lib", a.lib, "Mesh library")->required();
  ev->add_option("--split", a.split, "Split to evaluate");
  if (task) ev->add_option("--grasps", a.grasps, "Ground-truth task grasps (default <lib>/grasps)");
  ev->add_option("--out", a.out, "Output directory (eval.md, eval.json)")->required();
  if (!task) {
    add_gripper_option(ev, a.gripper);
    ev->add_flag("--views", a.views, "On the view labels of 'stability views' instead");
  }
  ev->callback([&ctx, ev, &a, kind] {
    ctx.action = [&ctx, ev, &a, kind] { std::cout << tog_eval(*ev, ctx, a, kind); };
  });
}

}  // namespace

void add_tog_commands(CLI::App& app, Context& ctx) {
  add_tog(app, ctx, "togt", nets::TogKind::kTask);
  add_tog(app, ctx, "togs", nets::TogKind::kStability);
}

}  // namespace tograsp::cli
