// tograsp demo: every stage that exists, at small scale, with a report.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <set>
#include <sstream>

#include "context.hpp"
#include "tograsp/core/config.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/mine/evaluate.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_trainer.hpp"
#include "tograsp/nets/seg.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;

namespace {

struct DemoConfig {
  int per_category = 10;
  int sheet_columns = 10;
  int grasps_per_object = 4;
  int task_grasps_per_object = 4;
  int synth_count = 512;
  int hops_epochs = 3, hops_batch = 32;
  int seg_epochs = 8, seg_batch = 16;
  int stability_per_object = 20, tog_epochs = 3;
};

// A count from the demo config, at least 1.
int count(const core::Config& c, const std::string& key, int fallback) {
  const int v = c.get_or(key, fallback);
  if (v < 1) throw core::InputError(c.where(key), "", "at least 1");
  return v;
}

DemoConfig read_demo_config(const core::Config& cfg) {
  cfg.check_keys({"objects", "grasps", "synth", "hops", "seg", "tog"});
  DemoConfig d;
  const core::Config o = cfg.section("objects");
  o.check_keys({"per_category", "sheet_columns"});
  d.per_category = count(o, "per_category", d.per_category);
  d.sheet_columns = count(o, "sheet_columns", d.sheet_columns);
  // Optional sections of positive counts: name, then key and field pairs.
  using Fields = std::vector<std::pair<std::string_view, int*>>;
  const std::vector<std::pair<std::string, Fields>> sections = {
      {"grasps",
       {{"per_object", &d.grasps_per_object}, {"task_per_object", &d.task_grasps_per_object}}},
      {"synth", {{"count", &d.synth_count}}},
      {"hops", {{"epochs", &d.hops_epochs}, {"batch", &d.hops_batch}}},
      {"seg", {{"epochs", &d.seg_epochs}, {"batch", &d.seg_batch}}},
      {"tog", {{"stability_per_object", &d.stability_per_object}, {"epochs", &d.tog_epochs}}}};
  for (const auto& [name, fields] : sections) {
    if (!cfg.has(name)) continue;
    const core::Config c = cfg.section(name);
    std::vector<std::string_view> keys;
    for (const auto& f : fields) keys.push_back(f.first);
    c.check_keys(keys);
    for (const auto& [key, field] : fields) *field = count(c, std::string(key), *field);
  }
  return d;
}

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

void run_demo(const CLI::App& cmd, const Context& ctx, const fs::path& out,
              const std::string& config_file, const fs::path& release) {
  const core::Config cfg = config_file.empty()
                               ? core::Config::parse(builtin_configs::kDemo, "<builtin>/demo.yaml")
                               : core::Config::load(config_file);
  const DemoConfig demo = read_demo_config(cfg);
  ctx.save_settings(cmd, out / "settings.json", {{"config", cfg.used()}});
  using clock = std::chrono::steady_clock;
  auto seconds_since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  std::string rows;

  auto t = clock::now();
  const fs::path lib = out / "library";
  generate(cmd, ctx, {"all"}, demo.per_category, lib, /*resume=*/true);
  sheet(lib, "", 0, demo.sheet_columns, false, out / "objects.png");
  sheet(lib, "", 2, 4, true, out / "voxels.png");
  const auto entries = objects::Library::open(lib).entries();
  rows += fmt::format("| objects (generate, voxelise) | {} objects in `library/` | {:.1f} s |\n",
                      entries.size(), seconds_since(t));

  t = clock::now();
  PlanArgs plan;
  plan.lib = lib.string();
  plan.resume = true;
  plan.options.per_object = demo.grasps_per_object;
  plan_grasps(cmd, ctx, plan);
  grasps_sheet(ctx, lib, lib / "grasps" / "realistic", 4, 2, out / "grasps.png");
  rows += fmt::format(
      "| human grasps, realistic rule (synthetic set) | {} per object in "
      "`library/grasps/realistic/` | {:.1f} s |\n",
      demo.grasps_per_object, seconds_since(t));

  t = clock::now();
  const auto reg = ctx.categories();
  std::set<std::string> tasks;
  for (const auto& c : reg.all()) tasks.insert(c.tasks.begin(), c.tasks.end());
  plan.split = "test";
  plan.options.per_object = demo.task_grasps_per_object;
  for (const auto& task : tasks) {
    plan.task = task;
    plan_grasps(cmd, ctx, plan);
    grasps_sheet(ctx, lib, lib / "grasps" / task, 4, 1, out / ("grasps-" + task + ".png"));
  }
  rows += fmt::format(
      "| human grasps per task (activity set), test-split objects | {} per object "
      "and task in `library/grasps/<task>/` | {:.1f} s |\n",
      demo.task_grasps_per_object, seconds_since(t));

  t = clock::now();
  SynthArgs synth;
  synth.lib = lib.string();
  synth.grasps = (lib / "grasps" / "realistic").string();
  synth.out = (out / "synth").string();
  synth.count = demo.synth_count;
  synth.resume = true;
  synth_generate(cmd, ctx, synth);
  synth_sheet(out / "synth", 8, out / "synth.png");
  rows += fmt::format(
      "| synthetic hand-object images (HOPS training set) | {} samples in `synth/` | {:.1f} s |\n",
      demo.synth_count, seconds_since(t));

  // HOPS: train on the synthetic set, evaluate on its novel-mesh test split, predict a few.
  t = clock::now();
  nets::TrainOptions train;
  train.data = out / "synth";
  train.out = out / "hops";
  train.epochs = demo.hops_epochs;
  train.batch_size = demo.hops_batch;
  train.resume = true;
  train.seed = ctx.seed;
  nets::train_hops(train);
  nets::EvalOptions eval;
  eval.data = train.data;
  const std::string hops_md =
      hops_eval(cmd, ctx, {"demo=" + train.out.string()}, eval, train.out.string());
  PredictArgs shown;
  shown.model = train.out.string();
  shown.data = train.data.string();
  shown.out = (out / "hops-predict").string();
  for (const auto& r : dataset::read_samples(train.data))
    if (r.at("split") == "test" && shown.indices.size() < 4)
      shown.indices.push_back(r.at("index").get<int>());
  hops_predict(cmd, ctx, shown);
  rows += fmt::format(
      "| HOPS network: {} epochs, evaluated on the novel-mesh test split | `hops/` "
      "(`eval.md`, `training.png`), `hops-predict/` | {:.1f} s |\n",
      demo.hops_epochs, seconds_since(t));

  t = clock::now();
  synth.grasps = (lib / "grasps").string();
  synth.out = (out / "activity").string();
  synth.count = std::max(64, demo.synth_count / 4);
  synth.activity = true;
  synth_generate(cmd, ctx, synth);
  synth_sheet(out / "activity", 6, out / "activity.png");
  rows += fmt::format(
      "| activity images (GUN-71 stand-in): task grasps on test objects | {} images, "
      "`activity/labels.txt` | {:.1f} s |\n",
      synth.count, seconds_since(t));

  // Pre-processing network and mining of the activity set, evaluated against its truth.
  t = clock::now();
  nets::SegTrainOptions seg;
  seg.data = out / "synth";
  seg.out = out / "seg";
  seg.epochs = demo.seg_epochs;
  seg.batch_size = demo.seg_batch;
  seg.resume = true;
  seg.seed = ctx.seed;
  nets::train_seg(seg);
  const auto seg_metrics = nets::evaluate_seg(nets::SegModel(seg.out), seg.data, "test");
  mine::MineOptions mo;
  mo.images = out / "activity";
  mo.labels = out / "activity" / "labels.txt";
  mo.out = out / "mined";
  mo.hops_model = train.out;
  mo.preprocessor = seg.out;
  mo.library = lib;
  mo.overlay_every = 8;
  mo.resume = true;
  const auto mined = mine::mine(mo, reg);
  const auto mine_rows = mine::evaluate_mining(mo.out, mo.images / "ground_truth.jsonl", lib, reg,
                                               grasp::Rules::builtin(reg));
  rows += fmt::format(
      "| segmentation network ({} epochs) and mining of the activity set | `seg/`, `mined/` "
      "(`summary.md`, `grasps/`, `distribution/`) | {:.1f} s |\n",
      demo.seg_epochs, seconds_since(t));

  // The release models (when shipped) on the same novel objects: HOPS beside the demo's,
  // mining with the release HOPS and segmentation; they drive the regions, the robot side and
  // the benchmark below, while the demo's own small models show that training works.
  const bool use_release = has_release_models(release);
  std::string release_md;
  if (use_release) {
    t = clock::now();
    nets::EvalOptions eo;
    eo.model = release / "hops", eo.data = train.data;
    const auto hops_release = nets::evaluate_hops(eo).at("all");
    eo.model = train.out;
    const auto hops_demo = nets::evaluate_hops(eo).at("all");
    mine::MineOptions rm = mo;
    rm.out = out / "mined-release";
    rm.hops_model = release / "hops";
    rm.preprocessor = release / "seg";
    const auto mined_release = mine::mine(rm, reg);
    const auto release_rows = mine::evaluate_mining(rm.out, rm.images / "ground_truth.jsonl", lib,
                                                    reg, grasp::Rules::builtin(reg));
    release_md = fmt::format(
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
        release.string(), demo.hops_epochs, hops_release.object_position_mm,
        hops_demo.object_position_mm, hops_release.object_orientation_deg,
        hops_demo.object_orientation_deg, hops_release.shape_f1, hops_demo.shape_f1,
        hops_release.hand.joint_mae_deg, hops_demo.hand.joint_mae_deg,
        task_part_share(release_rows), task_part_share(mine_rows), mined_release.mined,
        mined_release.images, mined.mined, mined.images, mine::evaluation_markdown(release_rows));
    rows += fmt::format(
        "| release models: HOPS evaluated, the activity set mined | `mined-release/` | {:.1f} s "
        "|\n",
        seconds_since(t));
  }
  // The models the regions, the robot side and the benchmark use.
  const std::string task_models = use_release ? release.string() : out.string();

  // Stability labels and TOG-S; TOG-T on the mined grasps (when there are any), evaluated on
  // the test objects' ground-truth task grasps; the regions of one test object per category.
  t = clock::now();
  LabelArgs labels;
  labels.lib = lib.string();
  labels.per_object = demo.stability_per_object;
  labels.resume = true;
  const std::string stability_md = stability_label(cmd, ctx, labels);
  TogArgs togs;
  togs.lib = lib.string();
  togs.out = togs.model = (out / "togs").string();
  togs.train.epochs = demo.tog_epochs;
  togs.train.resume = true;
  tog_train(cmd, ctx, togs, nets::TogKind::kStability);
  std::string tog_md = tog_eval(cmd, ctx, togs, nets::TogKind::kStability);
  std::string regions_md;
  if (mined.mined > 0) {
    TogArgs togt = togs;
    togt.mined = (out / "mined").string();
    togt.out = togt.model = (out / "togt").string();
    tog_train(cmd, ctx, togt, nets::TogKind::kTask);
    tog_md += "\n" + tog_eval(cmd, ctx, togt, nets::TogKind::kTask);
  } else {
    tog_md += "\nNo grasp was mined, so the demo's TOG-T was not trained.\n";
  }
  if (use_release) {
    TogArgs rel = togs;
    rel.model = (release / "togs").string(), rel.out = (out / "togs-release").string();
    tog_md += "\nThe release TOG-S on the same labels:\n\n" +
              tog_eval(cmd, ctx, rel, nets::TogKind::kStability);
    rel.model = (release / "togt").string(), rel.out = (out / "togt-release").string();
    tog_md += "\nThe release TOG-T (trained on mined grasps) on the same objects:\n\n" +
              tog_eval(cmd, ctx, rel, nets::TogKind::kTask);
  }
  // Regions, the robot side and the benchmark need a TOG-T: the release one, or the demo's.
  const bool have_togt = fs::exists(fs::path(task_models) / "togt" / "tog.pt");
  if (have_togt) {
    const auto library = objects::Library::open(lib);
    for (const auto& c : reg.all()) {
      const auto test = library.entries(c.name, "test");
      if (test.empty() || c.tasks.empty()) continue;
      RegionArgs ra;
      ra.lib = lib.string();
      ra.id = test[0].id;
      ra.task = c.tasks[0];
      ra.models = task_models;
      ra.out = (out / "regions" / (ra.id + "-" + ra.task)).string();
      regions_md += object_regions(cmd, ctx, ra) +
                    fmt::format("\n![{0}](regions/{0}-{1}/regions.png)\n\n", ra.id, ra.task);
    }
  }
  rows += fmt::format(
      "| stability labels ({} per object), TOG-S and TOG-T ({} epochs), task regions | "
      "`library/stability/`, `togs/`, `togt/`, `regions/` | {:.1f} s |\n",
      demo.stability_per_object, demo.tog_epochs, seconds_since(t));

  // The robot side: a simulated view of each category's first test object, grasps per task.
  t = clock::now();
  std::string robot_md;
  if (have_togt) {
    const auto library = objects::Library::open(lib);
    for (const auto& c : reg.all()) {
      const auto test = library.entries(c.name, "test");
      if (test.empty()) continue;
      const auto view = out / "robot" / (test[0].id + "-view");
      robot::SceneOptions scene;
      scene.yaw_deg = 20, scene.depth_noise = 0.001;
      write_simulated_view(ctx, library.load(test[0]).mesh, test[0].id, scene, view);
      for (const auto& task : c.tasks) {
        GraspArgs ga;
        ga.depth = (view / "depth.png").string(), ga.rgb = (view / "rgb.png").string();
        ga.intrinsics = (view / "intrinsics.yaml").string();
        ga.task = task, ga.category = c.name, ga.models = task_models;
        const std::string dir = test[0].id + "-" + task;
        ga.out = (out / "robot" / dir).string();
        robot_md += fmt::format(
            "#### {} / {}\n\n{}\n![{}](robot/{}/grasps.png)\n\n"
            "![{} regions](robot/{}/regions.png)\n\n",
            test[0].id, task, grasp_view(cmd, ctx, ga), dir, dir, dir, dir);
      }
    }
  } else {
    robot_md = "TOG-T was not trained, so the robot side did not run.\n";
  }
  rows += fmt::format(
      "| robot side: simulated views of novel objects, grasps per task | `robot/` | {:.1f} s |\n",
      seconds_since(t));
  // The execution benchmark on the same novel objects, one view per object and task.
  t = clock::now();
  std::string bench_md = "TOG-T was not trained, so the benchmark did not run.\n";
  if (have_togt) {
    BenchArgs ba;
    ba.lib = lib.string(), ba.models = task_models, ba.out = (out / "bench-tog").string();
    bench_md = bench_tog(cmd, ctx, ba);
  }
  rows += fmt::format(
      "| simulated execution benchmark (MuJoCo), ours vs TOG-S alone vs random | `bench-tog/` | "
      "{:.1f} s |\n",
      seconds_since(t));

  std::string report = "# tograsp demo\n\nSeed " + std::to_string(ctx.seed) +
                       ". Settings: `settings.json`.\n\n## Stages\n\n| stage | output | time |\n"
                       "|---|---|---|\n" +
                       rows;
  report +=
      "\n## Objects\n\nProcedural objects coloured by part:\n\n![objects](objects.png)\n\n"
      "Meshes and their 50^3 solid voxel grids:\n\n![voxels](voxels.png)\n\n"
      "## Human grasps\n\nRealistic rule (no grasp on a cap, a blade or a bowl):\n\n"
      "![grasps](grasps.png)\n";
  for (const auto& task : tasks) {
    report += fmt::format("\nTask `{}`:\n\n![{}](grasps-{}.png)\n", task, task, task);
  }
  report +=
      "\n## Synthetic images\n\nX with keypoints, boxes and object axes; right: X_H^c, X_O^c and "
      "X_O:\n\n"
      "![synth](synth.png)\n";
  // The evaluation's tables, one heading level down.
  report += "\n## HOPS (trained for " + std::to_string(demo.hops_epochs) +
            " epochs only: a smoke run, not the paper's figures)\n\n"
            "Test samples: retrieved mesh at the predicted pose (blue), object axes, predicted "
            "hand (yellow), true hand (white):\n\n![hops](hops-predict/overlay.png)\n\n"
            "Training curve: ![training](hops/training.png)\n";
  std::istringstream md(hops_md);
  std::string line;
  std::getline(md, line);  // the evaluation's title
  while (std::getline(md, line)) report += (line.rfind("## ", 0) == 0 ? "#" : "") + line + "\n";
  report += fmt::format(
      "\n## Mining (a smoke run: HOPS and the segmentation are barely trained)\n\n"
      "Segmentation on the synthetic test split ({} images): hand IoU {:.2f}, object IoU {:.2f}, "
      "category accuracy {:.2f}.\n\n{} activity images: {} mined, {} rejected "
      "(`mined/summary.md` has the reasons). Against the ground truth:\n\n{}\n",
      seg_metrics.images, seg_metrics.iou.at("hand"), seg_metrics.iou.at("object"),
      seg_metrics.category_accuracy, mined.images, mined.mined, mined.rejected,
      mine::evaluation_markdown(mine_rows));
  if (fs::exists(mo.out / "distribution" / "overview.png"))
    report +=
        "Mined contacts per category and "
        "task:\n\n![distribution](mined/distribution/overview.png)\n\n";
  if (fs::exists(mo.out / "overlays.png"))
    report +=
        "Overlays (masks, retrieved mesh, hand, outcome):\n\n![overlays](mined/overlays.png)\n";
  if (use_release) report += "\n## Release models\n\n" + release_md;
  const std::string whose =
      use_release ? "the release TOG-T and TOG-S" : "the demo's own TOG-T and TOG-S";
  report += "\n## Stability, TOG-S and TOG-T (smoke runs)\n\n" + stability_md + "\n" + tog_md +
            "\n### Regions (suitable, stability, valid; " + whose + ")\n\n" + regions_md +
            "\n## Robot side (simulated views of novel objects; " + whose + ")\n\n" + robot_md +
            "\n## Simulated execution benchmark (one view per object and task; " + whose +
            "; docs/results.md)\n\n" + bench_md;
  core::write_file_atomic(out / "report.md", report);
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
