// tograsp synth generate | stats | sheet
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/dataset/fhb.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

void synth_generate(const CLI::App& cmd, const Context& ctx, SynthArgs args) {
  if (args.count < 1) throw InputError("--count", std::to_string(args.count), "at least 1");
  const core::Shard shard = core::Shard::parse(args.shard);
  args.config.backgrounds = args.backgrounds;
  args.config.check();
  const auto reg = ctx.categories();
  const auto lib = objects::Library::open(args.lib);
  std::vector<dataset::GraspSet> sets;
  if (!args.activity) {
    sets = dataset::load_grasp_sets(lib, reg, args.grasps);
  } else {
    // Every task folder of the grasp root; held-out objects only (test, or val to tune on).
    if (args.activity_split != "test" && args.activity_split != "val")
      throw InputError("--activity-split", args.activity_split, "test or val");
    std::error_code ec;
    std::vector<fs::path> tasks;
    for (const auto& d : fs::directory_iterator(args.grasps, ec)) {
      if (d.is_directory() && d.path().filename() != grasp::kRealistic) tasks.push_back(d.path());
    }
    if (ec)
      throw InputError(args.grasps, "", "a grasp root with one folder per task (<lib>/grasps)");
    std::sort(tasks.begin(), tasks.end());
    for (const auto& t : tasks) {
      for (auto& set : dataset::load_grasp_sets(lib, reg, t)) {
        if (set.entry.split == args.activity_split) sets.push_back(std::move(set));
      }
    }
    if (sets.empty()) {
      throw InputError(
          args.grasps, "",
          "task grasps ('grasps plan --task') on " + args.activity_split + "-split objects");
    }
  }
  const hand::HandModel hand(grasp::builtin_hand_config().hand_length);
  dataset::WriteJob job;
  job.out = args.out;
  job.count = args.count;
  job.shard_index = shard.index;
  job.shard_count = shard.count;
  job.resume = args.resume;
  job.activity = args.activity;
  const nlohmann::json sources = {{"library", fs::absolute(args.lib).string()},
                                  {"grasps", fs::absolute(args.grasps).string()}};
  const auto stats = dataset::write_dataset(sets, hand, args.config, ctx.seed, job, sources);
  const std::string settings = shard.file("settings", ".json");
  ctx.save_settings(cmd, job.out / settings);
  std::vector<std::string> all, own, files;
  for (int s = 0; s < stats.shards; ++s) all.push_back(fmt::format("{:05d}", s));
  for (const int s : stats.own) own.push_back(all[s]), files.push_back("shards/" + all[s]);
  core::write_part(job.out, "synth-generate", shard.index, shard.count, ctx.shard_identity(cmd),
                   all, own, files, {"manifest.json"}, {settings});
  spdlog::info("wrote {} shards ({} samples), {} already there", stats.shards_written,
               stats.samples_written, stats.shards_skipped);
}

namespace {

void stats(const fs::path& dir) {
  const nlohmann::json m = dataset::read_manifest(dir);
  const auto samples = dataset::read_samples(dir, 0);
  std::map<std::string, int> per_split, per_category;
  double hand_vis = 0, object_vis = 0;
  for (const auto& s : samples) {
    per_split[s.at("split").get<std::string>()]++;
    per_category[s.at("category").get<std::string>()]++;
    hand_vis += s.at("visible_hand").get<double>();
    object_vis += s.at("visible_object").get<double>();
  }
  const int expected = m.at("count").get<int>();
  std::cout << fmt::format(
      "# Dataset {}\n\n{} of {} samples present ({})\n\n", dir.string(), samples.size(), expected,
      static_cast<int>(samples.size()) == expected ? "complete"
                                                   : "incomplete: run again with --resume");
  std::cout << "| split | samples |\n|---|---|\n";
  for (const auto& [k, v] : per_split) std::cout << fmt::format("| {} | {} |\n", k, v);
  std::cout << "\n| category | samples |\n|---|---|\n";
  for (const auto& [k, v] : per_category) std::cout << fmt::format("| {} | {} |\n", k, v);
  if (!samples.empty()) {
    std::cout << fmt::format("\nMean visible fraction: hand {:.2f}, object {:.2f}\n",
                             hand_vis / samples.size(), object_vis / samples.size());
  }
}

}  // namespace

// X with its labels drawn on: keypoints and skeleton, hand and object boxes, object axes.
void synth_sheet(const fs::path& dir, int count, const fs::path& png) {
  if (png.extension() != ".png") throw InputError("--out", png.string(), "a .png file");
  dataset::read_manifest(dir);
  const auto samples = dataset::read_samples(dir, count);
  if (samples.empty()) throw InputError(dir.string(), "shards", "at least one sample");
  const int scale = 2;
  std::vector<cv::Mat> tiles;
  for (const auto& s : samples) {
    const fs::path shard = s.at("shard_dir").get<std::string>();
    // Activity samples have only X (and their task); HOPS samples all four images.
    const bool activity = s.contains("image");
    auto load = [&](const char* key) {
      if (activity) {
        return std::string(key) == "x"
                   ? cv::imread((dir / s.at("image").get<std::string>()).string())
                   : cv::Mat(64, 64, CV_8UC3, cv::Scalar(255, 255, 255));
      }
      return cv::imread((shard / s.at("files").at(key).get<std::string>()).string());
    };
    const cv::Mat x = load("x"), hc = load("hand_crop"), xo = load("object_only"),
                  oc = load("object_crop");
    if (x.empty() || hc.empty() || xo.empty() || oc.empty())
      throw InputError(shard.string(), "images", "readable PNGs");
    cv::Mat big;
    cv::resize(x, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
    const auto& kp = s.at("keypoints_2d");
    std::array<Eigen::Vector2d, hand::kKeypoints> uv;
    for (int k = 0; k < hand::kKeypoints; ++k)
      uv[k] = {kp[k][0].get<double>(), kp[k][1].get<double>()};
    render::draw_hand(big, uv, cv::Scalar(0, 255, 255), scale);
    for (const char* b : {"box_hand", "box_object"}) {
      const auto& r = s.at(b);
      cv::rectangle(
          big,
          cv::Rect(r[0].get<int>() * scale, r[1].get<int>() * scale, r[2].get<int>() * scale,
                   r[3].get<int>() * scale),
          std::string(b) == "box_hand" ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 120, 0), 1);
    }
    const auto in = s.at("intrinsics");
    render::Camera camera;
    camera.fx = in[0], camera.fy = in[1], camera.cx = in[2], camera.cy = in[3];
    Eigen::Vector3d p;
    Eigen::Matrix3d w;
    for (int i = 0; i < 3; ++i) {
      p[i] = s.at("p_O")[i];
      for (int j = 0; j < 3; ++j) w(i, j) = s.at("W_O")[i][j];
    }
    render::draw_axes(big, camera, geometry::make_pose(w, p), 0.05, scale);
    const int h = big.rows;
    cv::Mat row(h, big.cols + h, CV_8UC3, cv::Scalar(255, 255, 255));
    big.copyTo(row(cv::Rect(0, 0, big.cols, h)));
    cv::Mat small;
    cv::resize(hc, small, cv::Size(h / 2, h / 2));
    small.copyTo(row(cv::Rect(big.cols, 0, h / 2, h / 2)));
    cv::resize(oc, small, cv::Size(h / 2, h / 2));
    small.copyTo(row(cv::Rect(big.cols + h / 2, 0, h / 2, h / 2)));
    cv::resize(xo, small, cv::Size(h / 2, h / 2));
    small.copyTo(row(cv::Rect(big.cols, h / 2, h / 2, h / 2)));
    cv::putText(row, s.at("category").get<std::string>() + " " + s.at("mesh_id").get<std::string>(),
                {big.cols + h / 2 + 4, h / 2 + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    cv::putText(row,
                fmt::format("vis h {:.2f} o {:.2f}", s.at("visible_hand").get<double>(),
                            s.at("visible_object").get<double>()),
                {big.cols + h / 2 + 4, h / 2 + 30}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    tiles.push_back(row);
  }
  core::write_png(png, core::tile_grid(tiles, 2));
  spdlog::info("wrote {} ({} samples)", png.string(), tiles.size());
}

void add_synth_commands(CLI::App& app, Context& ctx) {
  CLI::App* synth = app.add_subcommand("synth", "Synthetic hand-object images for HOPS");
  synth->require_subcommand(1);
  static std::string fhb_root, fhb_out;
  static dataset::FhbConvertOptions fhb;
  auto* fh = synth->add_subcommand(
      "fhb", "Convert the First-Person Hand Action Benchmark into a hand-only HOPS dataset");
  fh->add_option("--root", fhb_root, "FHB folder (Hand_pose_annotation_v1/, Video_files/)")
      ->required();
  fh->add_option("--out", fhb_out, "New dataset directory")->required();
  fh->add_option("--max-frames", fhb.max_frames, "At most this many frames (0: all)");
  fh->add_option("--frame-step", fhb.frame_step, "Every n-th frame of each sequence");
  fh->add_option("--image-size", fhb.image_size, "X size (pixels)");
  fh->add_option("--crop-size", fhb.crop_size, "X_H^c size (pixels)");
  fh->callback([&ctx, fh] {
    ctx.action = [&ctx, fh] {
      const auto s = dataset::convert_fhb(
          fhb_root, fhb_out, hand::HandModel(grasp::builtin_hand_config().hand_length), fhb);
      ctx.save_settings(*fh, fs::path(fhb_out) / "settings.json");
      spdlog::info("{} frames: {} written, {} without a colour image; IK error {:.2f} mm", s.frames,
                   s.written, s.missing_images, s.mean_ik_error_mm);
    };
  });
  static SynthArgs a;
  auto* gen = synth->add_subcommand("generate", "Render labelled samples into shards");
  gen->add_option("--lib", a.lib, "Library directory")->required();
  gen->add_option("--grasps", a.grasps, "Grasp directory, e.g. <lib>/grasps/realistic")->required();
  gen->add_option("--out", a.out, "Dataset directory")->required();
  gen->add_option("--count", a.count, "Samples");
  gen->add_option("--image-size", a.config.image_size, "X and X_O size (pixels)");
  gen->add_option("--crop-size", a.config.crop_size, "X_H^c and X_O^c size (pixels)");
  gen->add_option("--fov", a.config.fov_deg, "Horizontal field of view (degrees)");
  gen->add_option("--min-distance", a.config.min_distance, "Nearest object distance (m)");
  gen->add_option("--max-distance", a.config.max_distance, "Farthest object distance (m)");
  gen->add_option("--shard-size", a.config.shard_size, "Samples per shard");
  gen->add_option("--backgrounds", a.backgrounds,
                  "Folder of background images (default: procedural)");
  gen->add_option("--shard", a.shard, "Write only shards s with s % N == i");
  gen->add_flag("--resume", a.resume, "Keep the shards already written");
  gen->add_flag("--activity", a.activity,
                "The activity set: task grasps from every <grasps>/<task>/ on test objects, images "
                "labelled with their task only");
  gen->add_option("--activity-split", a.activity_split,
                  "Objects of the activity set: test (default) or val (to tune mining on)");
  gen->callback([&ctx, gen] { ctx.action = [&ctx, gen] { synth_generate(*gen, ctx, a); }; });

  static std::string data, png;
  static int count = 8;
  auto* st =
      synth->add_subcommand("stats", "Counts per split and category, completeness (Markdown)");
  st->add_option("--data", data, "Dataset directory")->required();
  st->callback([&ctx] { ctx.action = [] { stats(data); }; });
  auto* sh = synth->add_subcommand("sheet", "Samples with keypoints, boxes and object axes drawn");
  sh->add_option("--data", data, "Dataset directory")->required();
  sh->add_option("--out", png, "Output .png")->required();
  sh->add_option("--count", count, "Samples to draw")->check(CLI::Range(1, 256));
  sh->callback([&ctx] { ctx.action = [] { synth_sheet(data, count, png); }; });
}

}  // namespace tograsp::cli
