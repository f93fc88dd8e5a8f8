// tograsp demo: every stage that exists, at small scale, with a report.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <set>
#include <sstream>

#include "context.hpp"
#include "demo_config.hpp"
#include "tograsp/core/config.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/mine/evaluate.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_train.hpp"
#include "tograsp/nets/seg.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;

namespace {

// The release models of `dir` (HOPS, segmentation, TOG-T, TOG-S) when all of them are there.
bool has_release_models(const fs::path& dir) {
  for (const char* f : {"hops/last.pt", "seg/seg.pt", "togt/tog.pt", "togs/tog.pt"})
    if (!fs::is_regular_file(dir / f)) return false;
  return true;
}

// The share of mined grasps with the contact on the task's part, over pour, cut and stir.
std::string task_part_share(const std::vector<mine::PairEvaluation>& rows) {
  int on = 0, mined = 0;
  for (const auto& r : rows)
    if (r.task == "pour" || r.task == "cut" || r.task == "stir") on += r.on_part, mined += r.mined;
  return mined ? fmt::format("{:.0f} % ({} of {})", 100.0 * on / mined, on, mined) : "none mined";
}

// What the stages share: where they write, what they made, and the report's sections.
struct Demo {
  Demo(const CLI::App& cmd, const Context& ctx, fs::path out, fs::path release, DemoConfig config,
       objects::CategoryRegistry reg)
      : cmd(cmd),
        ctx(ctx),
        out(out),
        release(std::move(release)),
        lib(out / "library"),
        config(config),
        reg(std::move(reg)) {}
  const CLI::App& cmd;
  const Context& ctx;
  fs::path out, release, lib;
  DemoConfig config;
  objects::CategoryRegistry reg;
  std::set<std::string> tasks;  // of every category
  PlanArgs plan;
  SynthArgs synth;
  nets::HopsTrainOptions hops;
  mine::MineOptions mined_options;
  mine::MineStats mined;
  std::vector<mine::PairEvaluation> mine_rows;
  nets::SegMetrics seg_metrics;
  bool use_release = false;  // the release models are there: they drive regions, robot, bench
  std::string task_models;   // the models regions, the robot side and the benchmark use
  bool have_togt = false;
  std::string hops_md, release_md, stability_md, tog_md, regions_md, robot_md, bench_md;
};

// A stage's row of the report's table: what it did and where its output is; empty to skip.
struct Row {
  std::string stage, output;
};

Row objects_stage(Demo& d) {
  generate(d.cmd, d.ctx, {"all"}, d.config.per_category, d.lib, /*resume=*/true);
  sheet(d.lib, "", 0, d.config.sheet_columns, false, d.out / "objects.png");
  sheet(d.lib, "", 2, 4, true, d.out / "voxels.png");
  const auto entries = objects::Library::open(d.lib).entries();
  return {"objects (generate, voxelise)", fmt::format("{} objects in `library/`", entries.size())};
}

Row grasps_stage(Demo& d) {
  d.plan.lib = d.lib.string();
  d.plan.resume = true;
  d.plan.options.per_object = d.config.grasps_per_object;
  plan_grasps(d.cmd, d.ctx, d.plan);
  grasps_sheet(d.ctx, d.lib, d.lib / "grasps" / "realistic", 4, 2, d.out / "grasps.png");
  return {"human grasps, realistic rule (synthetic set)",
          fmt::format("{} per object in `library/grasps/realistic/`", d.config.grasps_per_object)};
}

Row task_grasps_stage(Demo& d) {
  d.plan.split = "test";
  d.plan.options.per_object = d.config.task_grasps_per_object;
  for (const auto& task : d.tasks) {
    d.plan.task = task;
    plan_grasps(d.cmd, d.ctx, d.plan);
    grasps_sheet(d.ctx, d.lib, d.lib / "grasps" / task, 4, 1, d.out / ("grasps-" + task + ".png"));
  }
  return {"human grasps per task (activity set), test-split objects",
          fmt::format("{} per object and task in `library/grasps/<task>/`",
                      d.config.task_grasps_per_object)};
}

Row synth_stage(Demo& d) {
  d.synth.lib = d.lib.string();
  d.synth.grasps = (d.lib / "grasps" / "realistic").string();
  d.synth.out = (d.out / "synth").string();
  d.synth.count = d.config.synth_count;
  d.synth.resume = true;
  synth_generate(d.cmd, d.ctx, d.synth);
  synth_sheet(d.out / "synth", 8, d.out / "synth.png");
  return {"synthetic hand-object images (HOPS training set)",
          fmt::format("{} samples in `synth/`", d.config.synth_count)};
}

// HOPS: train on the synthetic set, evaluate on its novel-mesh test split, predict a few.
Row hops_stage(Demo& d) {
  d.hops.data = d.out / "synth";
  d.hops.out = d.out / "hops";
  d.hops.epochs = d.config.hops_epochs;
  d.hops.batch_size = d.config.hops_batch;
  d.hops.resume = true;
  d.hops.seed = d.ctx.seed;
  nets::train_hops(d.hops);
  nets::HopsEvalOptions eval;
  eval.data = d.hops.data;
  d.hops_md = hops_eval(d.cmd, d.ctx, {"demo=" + d.hops.out.string()}, eval, d.hops.out.string());
  PredictArgs shown;
  shown.model = d.hops.out.string();
  shown.data = d.hops.data.string();
  shown.out = (d.out / "hops-predict").string();
  for (const auto& r : dataset::read_samples(d.hops.data))
    if (r.at("split") == "test" && shown.indices.size() < 4)
      shown.indices.push_back(r.at("index").get<int>());
  hops_predict(d.cmd, d.ctx, shown);
  return {fmt::format("HOPS network: {} epochs, evaluated on the novel-mesh test split",
                      d.config.hops_epochs),
          "`hops/` (`eval.md`, `training.png`), `hops-predict/`"};
}

Row activity_stage(Demo& d) {
  d.synth.grasps = (d.lib / "grasps").string();
  d.synth.out = (d.out / "activity").string();
  d.synth.count = std::max(64, d.config.synth_count / 4);
  d.synth.activity = true;
  synth_generate(d.cmd, d.ctx, d.synth);
  synth_sheet(d.out / "activity", 6, d.out / "activity.png");
  return {"activity images (GUN-71 stand-in): task grasps on test objects",
          fmt::format("{} images, `activity/labels.txt`", d.synth.count)};
}

// Pre-processing network and mining of the activity set, evaluated against its truth.
Row mining_stage(Demo& d) {
  nets::SegTrainOptions seg;
  seg.data = d.out / "synth";
  seg.out = d.out / "seg";
  seg.epochs = d.config.seg_epochs;
  seg.batch_size = d.config.seg_batch;
  seg.resume = true;
  seg.seed = d.ctx.seed;
  nets::train_seg(seg);
  d.seg_metrics = nets::evaluate_seg(nets::SegModel(seg.out), seg.data, "test");
  auto& mo = d.mined_options;
  mo.images = d.out / "activity";
  mo.labels = d.out / "activity" / "labels.txt";
  mo.out = d.out / "mined";
  mo.hops_model = d.hops.out;
  mo.preprocessor = seg.out;
  mo.library = d.lib;
  mo.overlay_every = 8;
  mo.resume = true;
  d.mined = mine::mine(mo, d.reg);
  d.mine_rows = mine::evaluate_mining(mo.out, mo.images / "ground_truth.jsonl", d.lib, d.reg,
                                      grasp::Rules::builtin(d.reg));
  return {fmt::format("segmentation network ({} epochs) and mining of the activity set",
                      d.config.seg_epochs),
          "`seg/`, `mined/` (`summary.md`, `grasps/`, `distribution/`)"};
}

// The release models (when shipped) on the same novel objects: HOPS beside the demo's,
// mining with the release HOPS and segmentation; they drive the regions, the robot side and
// the benchmark below, while the demo's own small models show that training works.
Row release_stage(Demo& d) {
  if (!d.use_release) return {};
  nets::HopsEvalOptions eo;
  eo.model = d.release / "hops", eo.data = d.hops.data;
  const auto hops_release = nets::evaluate_hops(eo).at("all");
  eo.model = d.hops.out;
  const auto hops_demo = nets::evaluate_hops(eo).at("all");
  mine::MineOptions rm = d.mined_options;
  rm.out = d.out / "mined-release";
  rm.hops_model = d.release / "hops";
  rm.preprocessor = d.release / "seg";
  const auto mined_release = mine::mine(rm, d.reg);
  const auto release_rows = mine::evaluate_mining(rm.out, rm.images / "ground_truth.jsonl", d.lib,
                                                  d.reg, grasp::Rules::builtin(d.reg));
  d.release_md = fmt::format(
      "Release models: `{}` (models/MODELS.md has how each was trained and its full "
      "evaluation). Here on this demo's novel objects, beside the paper (RA-L 2020, Fig. 5 and "
      "Fig. 9, H-PC with the hand) and the demo's own {}-epoch HOPS:\n\n"
      "| figure | paper | release | demo |\n|---|---|---|---|\n"
      "| HOPS object position (mm) | 17.9 | {:.1f} | {:.1f} |\n"
      "| HOPS object orientation (deg) | 35.6 | {:.1f} | {:.1f} |\n"
      "| HOPS shape retrieval F1 | 0.72 | {:.2f} | {:.2f} |\n"
      "| HOPS hand joint angles MAE (deg) | - | {:.1f} | {:.1f} |\n"
      "| mining: contacts on the task's part (pour, cut, stir) | - | {} | {} |\n"
      "| mining: activity images mined | - | {} of {} | {} of {} |\n\n"
      "Mining with the release models, against the ground truth:\n\n{}\n",
      d.release.string(), d.config.hops_epochs, hops_release.object_position_mm,
      hops_demo.object_position_mm, hops_release.object_orientation_deg,
      hops_demo.object_orientation_deg, hops_release.shape_f1, hops_demo.shape_f1,
      hops_release.hand.joint_mae_deg, hops_demo.hand.joint_mae_deg, task_part_share(release_rows),
      task_part_share(d.mine_rows), mined_release.mined, mined_release.images, d.mined.mined,
      d.mined.images, mine::evaluation_markdown(release_rows));
  return {"release models: HOPS evaluated, the activity set mined", "`mined-release/`"};
}

// Stability labels and TOG-S; TOG-T on the mined grasps (when there are any), evaluated on
// the test objects' ground-truth task grasps; the regions of one test object per category.
Row tog_stage(Demo& d) {
  LabelArgs labels;
  labels.lib = d.lib.string();
  labels.per_object = d.config.stability_per_object;
  labels.resume = true;
  d.stability_md = stability_label(d.cmd, d.ctx, labels);
  TogArgs togs;
  togs.lib = d.lib.string();
  togs.out = togs.model = (d.out / "togs").string();
  togs.train.epochs = d.config.tog_epochs;
  togs.train.resume = true;
  tog_train(d.cmd, d.ctx, togs, nets::TogKind::kStability);
  d.tog_md = tog_eval(d.cmd, d.ctx, togs, nets::TogKind::kStability);
  if (d.mined.mined > 0) {
    TogArgs togt = togs;
    togt.mined = (d.out / "mined").string();
    togt.out = togt.model = (d.out / "togt").string();
    tog_train(d.cmd, d.ctx, togt, nets::TogKind::kTask);
    d.tog_md += "\n" + tog_eval(d.cmd, d.ctx, togt, nets::TogKind::kTask);
  } else {
    d.tog_md += "\nNo grasp was mined, so the demo's TOG-T was not trained.\n";
  }
  if (d.use_release) {
    TogArgs rel = togs;
    rel.model = (d.release / "togs").string(), rel.out = (d.out / "togs-release").string();
    d.tog_md += "\nThe release TOG-S on the same labels:\n\n" +
                tog_eval(d.cmd, d.ctx, rel, nets::TogKind::kStability);
    rel.model = (d.release / "togt").string(), rel.out = (d.out / "togt-release").string();
    d.tog_md += "\nThe release TOG-T (trained on mined grasps) on the same objects:\n\n" +
                tog_eval(d.cmd, d.ctx, rel, nets::TogKind::kTask);
  }
  // Regions, the robot side and the benchmark need a TOG-T: the release one, or the demo's.
  d.have_togt = fs::exists(fs::path(d.task_models) / "togt" / "tog.pt");
  if (d.have_togt) {
    const auto library = objects::Library::open(d.lib);
    for (const auto& c : d.reg.all()) {
      const auto test = library.entries(c.name, "test");
      if (test.empty() || c.tasks.empty()) continue;
      RegionArgs ra;
      ra.lib = d.lib.string();
      ra.id = test[0].id;
      ra.task = c.tasks[0];
      ra.models = d.task_models;
      ra.out = (d.out / "regions" / (ra.id + "-" + ra.task)).string();
      d.regions_md += object_regions(d.cmd, d.ctx, ra) +
                      fmt::format("\n![{0}](regions/{0}-{1}/regions.png)\n\n", ra.id, ra.task);
    }
  }
  return {fmt::format("stability labels ({} per object), TOG-S and TOG-T ({} epochs), task regions",
                      d.config.stability_per_object, d.config.tog_epochs),
          "`library/stability/`, `togs/`, `togt/`, `regions/`"};
}

// The robot side: a simulated view of each category's first test object, grasps per task.
Row robot_stage(Demo& d) {
  if (!d.have_togt) {
    d.robot_md = "TOG-T was not trained, so the robot side did not run.\n";
  } else {
    const auto library = objects::Library::open(d.lib);
    for (const auto& c : d.reg.all()) {
      const auto test = library.entries(c.name, "test");
      if (test.empty()) continue;
      const auto view = d.out / "robot" / (test[0].id + "-view");
      robot::SceneOptions scene;
      scene.yaw_deg = 20, scene.depth_noise = 0.001;
      write_simulated_view(d.ctx, library.load(test[0]).mesh, test[0].id, scene, view);
      for (const auto& task : c.tasks) {
        GraspArgs ga;
        ga.depth = (view / "depth.png").string(), ga.rgb = (view / "rgb.png").string();
        ga.intrinsics = (view / "intrinsics.yaml").string();
        ga.task = task, ga.category = c.name, ga.models = d.task_models;
        const std::string dir = test[0].id + "-" + task;
        ga.out = (d.out / "robot" / dir).string();
        d.robot_md += fmt::format(
            "#### {} / {}\n\n{}\n![{}](robot/{}/grasps.png)\n\n"
            "![{} regions](robot/{}/regions.png)\n\n",
            test[0].id, task, grasp_view(d.cmd, d.ctx, ga), dir, dir, dir, dir);
      }
    }
  }
  return {"robot side: simulated views of novel objects, grasps per task", "`robot/`"};
}

// The execution benchmark on the same novel objects, one view per object and task.
Row bench_stage(Demo& d) {
  d.bench_md = "TOG-T was not trained, so the benchmark did not run.\n";
  if (d.have_togt) {
    BenchArgs ba;
    ba.lib = d.lib.string(), ba.models = d.task_models, ba.out = (d.out / "bench-tog").string();
    d.bench_md = bench_tog(d.cmd, d.ctx, ba);
  }
  return {"simulated execution benchmark (MuJoCo), ours vs TOG-S alone vs random", "`bench-tog/`"};
}

// The report: the stages' table, then each stage's pictures and tables.
std::string demo_report(const Demo& d, const std::string& rows) {
  std::string report = "# tograsp demo\n\nSeed " + std::to_string(d.ctx.seed) +
                       ". Settings: `settings.json`.\n\n## Stages\n\n| stage | output | time |\n"
                       "|---|---|---|\n" +
                       rows;
  report +=
      "\n## Objects\n\nProcedural objects coloured by part:\n\n![objects](objects.png)\n\n"
      "Meshes and their 50^3 solid voxel grids:\n\n![voxels](voxels.png)\n\n"
      "## Human grasps\n\nRealistic rule (no grasp on a cap, a blade or a bowl):\n\n"
      "![grasps](grasps.png)\n";
  for (const auto& task : d.tasks) {
    report += fmt::format("\nTask `{}`:\n\n![{}](grasps-{}.png)\n", task, task, task);
  }
  report +=
      "\n## Synthetic images\n\nX with keypoints, boxes and object axes; right: X_H^c, X_O^c and "
      "X_O:\n\n"
      "![synth](synth.png)\n";
  // The evaluation's tables, one heading level down.
  report += "\n## HOPS (trained for " + std::to_string(d.config.hops_epochs) +
            " epochs only: a smoke run, not the paper's figures)\n\n"
            "Test samples: retrieved mesh at the predicted pose (blue), object axes, predicted "
            "hand (yellow), true hand (white):\n\n![hops](hops-predict/overlay.png)\n\n"
            "Training curve: ![training](hops/training.png)\n";
  std::istringstream md(d.hops_md);
  std::string line;
  std::getline(md, line);  // the evaluation's title
  while (std::getline(md, line)) report += (line.rfind("## ", 0) == 0 ? "#" : "") + line + "\n";
  report += fmt::format(
      "\n## Mining (a smoke run: HOPS and the segmentation are barely trained)\n\n"
      "Segmentation on the synthetic test split ({} images): hand IoU {:.2f}, object IoU {:.2f}, "
      "category accuracy {:.2f}.\n\n{} activity images: {} mined, {} rejected "
      "(`mined/summary.md` has the reasons). Against the ground truth:\n\n{}\n",
      d.seg_metrics.images, d.seg_metrics.iou.at("hand"), d.seg_metrics.iou.at("object"),
      d.seg_metrics.category_accuracy, d.mined.images, d.mined.mined, d.mined.rejected,
      mine::evaluation_markdown(d.mine_rows));
  const fs::path& mined = d.mined_options.out;
  if (fs::exists(mined / "distribution" / "overview.png"))
    report +=
        "Mined contacts per category and "
        "task:\n\n![distribution](mined/distribution/overview.png)\n\n";
  if (fs::exists(mined / "overlays.png"))
    report +=
        "Overlays (masks, retrieved mesh, hand, outcome):\n\n![overlays](mined/overlays.png)\n";
  if (d.use_release) report += "\n## Release models\n\n" + d.release_md;
  const std::string whose =
      d.use_release ? "the release TOG-T and TOG-S" : "the demo's own TOG-T and TOG-S";
  report += "\n## Stability, TOG-S and TOG-T (smoke runs)\n\n" + d.stability_md + "\n" + d.tog_md +
            "\n### Regions (suitable, stability, valid; " + whose + ")\n\n" + d.regions_md +
            "\n## Robot side (simulated views of novel objects; " + whose + ")\n\n" + d.robot_md +
            "\n## Simulated execution benchmark (one view per object and task; " + whose +
            "; docs/results.md)\n\n" + d.bench_md;
  return report;
}

void run_demo(const CLI::App& cmd, const Context& ctx, const fs::path& out,
              const std::string& config_file, const fs::path& release) {
  const core::Config cfg = config_file.empty()
                               ? core::Config::parse(builtin_configs::kDemo, "<builtin>/demo.yaml")
                               : core::Config::load(config_file);
  Demo d(cmd, ctx, out, release, read_demo_config(cfg), ctx.categories());
  ctx.save_settings(cmd, out / "settings.json", {{"config", cfg.used()}});
  for (const auto& c : d.reg.all()) d.tasks.insert(c.tasks.begin(), c.tasks.end());
  d.use_release = has_release_models(release);
  d.task_models = d.use_release ? release.string() : out.string();
  // In the order of the data flow: each stage reads what the ones before it wrote.
  const std::vector<Row (*)(Demo&)> stages = {
      objects_stage, grasps_stage,  task_grasps_stage, synth_stage, hops_stage, activity_stage,
      mining_stage,  release_stage, tog_stage,         robot_stage, bench_stage};
  std::string rows;
  for (const auto stage : stages) {
    const auto start = std::chrono::steady_clock::now();
    const Row row = stage(d);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!row.stage.empty())
      rows += fmt::format("| {} | {} | {:.1f} s |\n", row.stage, row.output, seconds);
  }
  core::write_file_atomic(out / "report.md", demo_report(d, rows));
  spdlog::info("demo finished; report: {}", (out / "report.md").string());
}

}  // namespace

void add_demo_command(CLI::App& app, Context& ctx) {
  auto* demo = app.add_subcommand("demo", "Run every built stage at small scale, with a report");
  static std::string out = "demo-out", config, models;
  demo->add_option("--out", out, "Output directory (resumable)");
  demo->add_option("--config", config, "Demo YAML (default: the built-in configs/demo.yaml)");
  add_models_option(demo, models,
                    "release models for mining, regions, the robot side and the benchmark, "
                    "when it holds hops/, seg/, togt/ and togs/");
  demo->callback(
      [&ctx, demo] { ctx.action = [&ctx, demo] { run_demo(*demo, ctx, out, config, models); }; });
}

}  // namespace tograsp::cli
