// tograsp bench tog: the simulated task-oriented grasping benchmark (docs/results.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>

#include "context.hpp"
#include "tograsp/core/config.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/objects/part_boxes.hpp"
#include "tograsp/objects/sheet.hpp"
#include "tograsp/render/renderer.hpp"
#include "tograsp/sim/execution.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// A grasp as trials.jsonl and candidates.jsonl hold it: 16 numbers, row-major, object frame.
std::vector<double> row_major(const geometry::Pose& T_object_gripper) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> T = T_object_gripper.matrix();
  return {T.data(), T.data() + 16};
}

// The YCB meshes named in `parts_file`, imported (with its `up` where it gives one, as
// `objects import --up`) and labelled by its part boxes. A mesh that cannot be imported is
// left out with a warning and a row of `skipped` (Markdown); a malformed entry is an error.
std::vector<eval::BenchObject> ycb_objects(const objects::CategoryRegistry& reg,
                                           const fs::path& dir, const core::Config& cfg,
                                           std::string& skipped) {
  cfg.check_keys({"objects", "negatives"});
  const auto list = cfg.section("objects");
  std::vector<eval::BenchObject> out;
  for (const auto& name : list.keys()) {
    const auto o = list.section(name);
    o.check_keys({"file", "category", "rest", "parts", "up"});
    const auto& cat = reg.get(o.get<std::string>("category"), list.where(name) + ".category");
    std::vector<objects::PartBox> boxes;
    const auto parts = o.section("parts");
    for (const auto& part : parts.keys()) {
      const auto b = parts.section(part);
      b.check_keys({"axis", "from", "to"});
      const std::string axis = b.get<std::string>("axis");
      if (axis != "x" && axis != "y" && axis != "z")
        throw InputError(b.where("axis"), axis, "x, y or z");
      boxes.push_back({part, axis[0] - 'x', b.get<double>("from"), b.get<double>("to")});
    }
    const fs::path file = dir / o.get<std::string>("file");
    objects::ImportChoices choices;
    if (o.has("up"))
      choices.up = objects::parse_up_direction(o.get<std::string>("up"), o.where("up"));
    geometry::Mesh mesh;
    try {
      // Scans carry a few zero-area faces: dropped, as `objects import --repair` does.
      mesh = objects::import_mesh(file, cat, {1.0, true}, choices).mesh;
    } catch (const InputError& e) {
      spdlog::warn("bench tog: {} left out: {}", name, e.what());
      if (skipped.empty())
        skipped = "\nMeshes left out (not importable):\n\n| mesh | why |\n|---|---|\n";
      skipped += fmt::format("| {} | {} |\n", name, e.what());
      continue;
    }
    objects::label_parts(mesh, cat, boxes, o.get<std::string>("rest"), list.where(name));
    out.push_back({"ycb_" + name, cat.name, "ycb", std::move(mesh)});
  }
  return out;
}

// The negatives of `cfg` (meshes of no category) imported as each category: a table of the
// verdicts; an import that is not refused is marked as the failure it is.
std::string negatives_markdown(const objects::CategoryRegistry& reg, const fs::path& dir,
                               const core::Config& cfg) {
  if (!cfg.has("negatives")) return "";
  const auto list = cfg.section("negatives");
  std::string md =
      "\nNegatives (meshes of no category), imported as each category:\n\n"
      "| mesh | as | verdict |\n|---|---|---|\n";
  for (const auto& name : list.keys()) {
    const fs::path file = dir / list.get<std::string>(name);
    if (!fs::is_regular_file(file))
      throw InputError(list.where(name), file.string(), "an existing mesh file");
    for (const auto& c : reg.names()) {
      std::string verdict = "**accepted: not refused**";
      try {
        objects::import_mesh(file, reg.get(c), {1.0, true});
      } catch (const InputError& e) {
        verdict = std::string("refused: ") + e.what();
        // The file's path is the same on every row.
        if (verdict.find(file.string() + ": ") != std::string::npos)
          verdict.erase(verdict.find(file.string()), file.string().size() + 2);
      }
      md += fmt::format("| {} | {} | {} |\n", name, c, verdict);
    }
  }
  return md;
}

}  // namespace

std::string bench_tog(const CLI::App& cmd, const Context& ctx, BenchArgs a) {
  const auto reg = ctx.categories();
  const auto rules = grasp::Rules::builtin(reg);
  std::vector<eval::BenchObject> objects;
  const auto lib = objects::Library::open(a.lib);
  for (const auto& c : reg.names()) {
    int n = 0;
    for (const auto& e : lib.entries(c, a.split)) {
      if (a.max_per_category > 0 && n++ >= a.max_per_category) break;
      objects.push_back({e.id, e.category, "procedural", lib.load(e).mesh});
    }
  }
  // Thin handles lying flat: each procedural object of a category that goes on a rest.
  const std::size_t procedural = objects.size();
  for (const double mm : a.flat_handles)
    for (std::size_t i = 0; i < procedural; ++i) {
      const auto& rest = a.options.on_rest;
      if (std::find(rest.begin(), rest.end(), objects[i].category) != rest.end())
        objects.push_back(eval::flatten_handle(objects[i], mm / 1000));
    }
  std::string negatives;
  if (!a.ycb.empty()) {
    const auto parts = a.ycb_parts.empty()
                           ? core::Config::parse(builtin_configs::kYcb, "<builtin>/ycb.yaml")
                           : core::Config::load(a.ycb_parts);
    std::string skipped;
    for (auto& o : ycb_objects(reg, a.ycb, parts, skipped)) objects.push_back(std::move(o));
    negatives = skipped + negatives_markdown(reg, a.ycb, parts);
  }
  if (objects.empty()) throw InputError(a.lib, "split " + a.split, "objects to run on");
  a.options.seed = ctx.seed;
  a.options.gripper = grasp::Gripper::load(a.gripper);
  a.options.errors = sim::ErrorModel::load(a.error_model);
  std::vector<eval::StudyCandidate> study;
  std::vector<eval::StudyView> study_views;
  if (a.study) a.options.study = &study, a.options.study_views = &study_views;
  const auto start = std::chrono::steady_clock::now();
  const auto trials = eval::run_execution(objects, reg, rules, a.models, a.options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int views = 0, lifts = 0;
  for (const auto& t : trials) views += t.method == "ours", lifts += t.executed + t.robust_executed;
  const std::string md =
      eval::execution_markdown(trials) + negatives +
      fmt::format(
          "\nThe product ranks by TOG-S's output made a probability, its odds / {:.2f} "
          "(`--stability-weight`).\n\n{} views ({} trials, {} lift trials) in {:.0f} s: {:.2f} "
          "views/s, {:.1f} trials/s on {} threads\n",
          a.options.candidates.stability_weight != 0
              ? a.options.candidates.stability_weight
              : nets::tog_positive_weight(fs::path(a.models) / a.options.gripper.folder("togs")),
          views, trials.size(), lifts, seconds, views / seconds, trials.size() / seconds,
          core::resolve_threads(0));
  core::write_dir_atomic(a.out, [&](const fs::path& tmp) {
    std::string jsonl;
    for (const auto& t : trials) {
      nlohmann::json j{{"object", t.object},           {"category", t.category},
                       {"source", t.source},           {"task", t.task},
                       {"method", t.method},           {"view", t.view},
                       {"selected", t.selected},       {"held", t.held},
                       {"on_task", t.on_task},         {"outcome", t.outcome},
                       {"task_score", t.task_score},   {"stability", t.stability},
                       {"executed", t.executed},       {"robust_trials", t.robust_trials},
                       {"robust_held", t.robust_held}, {"robust_success", t.robust_success}};
      if (t.method == "oracle") {
        j["robust_selection"] = t.robust_selection;
        if (t.robust_executed > 0) j["T_robust"] = row_major(t.T_robust);
      }
      // The grasp a method executed, or the oracle's success: row-major, object frame.
      if (t.executed > 0 || (t.held && t.on_task))
        j["T_object_gripper"] = row_major(t.T_object_gripper);
      jsonl += j.dump() + "\n";
    }
    core::write_file_atomic(tmp / "trials.jsonl", jsonl);
    if (a.study) {
      std::string rows;
      for (const auto& c : study)
        rows += nlohmann::json{{"object", c.object},
                               {"source", c.source},
                               {"category", c.category},
                               {"task", c.task},
                               {"view", c.view},
                               {"task_score", c.task_score},
                               {"truth_score", c.truth_score},
                               {"stability", c.stability},
                               {"on_task", c.on_task},
                               {"held", c.held},
                               {"T_object_gripper", row_major(c.T_object_gripper)}}
                    .dump() +
                "\n";
      core::write_file_atomic(tmp / "candidates.jsonl", rows);
      // One text file per view: x y z nx ny nz (m), the true object frame, as numpy.loadtxt reads.
      for (const auto& v : study_views) {
        std::string xyz;
        for (std::size_t i = 0; i < v.points.size(); ++i) {
          const auto &p = v.points[i], &n = v.normals[i];
          xyz += fmt::format("{:.5f} {:.5f} {:.5f} {:.4f} {:.4f} {:.4f}\n", p.x(), p.y(), p.z(),
                             n.x(), n.y(), n.z());
        }
        core::write_file_atomic(
            tmp / "views" / fmt::format("{}_{}_{}.xyz", v.object, v.task, v.view), xyz);
      }
    }
    core::write_file_atomic(tmp / "execution.md", "# Simulated execution benchmark\n\n" + md);
    core::write_file_atomic(tmp / "error-model.json", a.options.errors.to_json().dump(2) + "\n");
    std::vector<cv::Mat> tiles;
    for (const auto& o : objects)
      if (o.source == "ycb")
        tiles.push_back(render::render_preview(o.mesh, objects::sheet_part_colours(o.mesh),
                                               objects::sheet_view(o.category), 256));
    if (!tiles.empty())
      core::write_png(tmp / "ycb-parts.png",
                      core::tile_grid(tiles, static_cast<int>(tiles.size())));
    ctx.save_settings(cmd, tmp / "settings-bench.json");
  });
  return md;
}

void add_bench_commands(CLI::App& app, Context& ctx) {
  auto* bench = app.add_subcommand("bench", "Benchmarks that need the whole pipeline");
  bench->require_subcommand(1);
  static BenchArgs a;
  auto* tog = bench->add_subcommand(
      "tog", "Simulated task-oriented grasping: view, robot side, MuJoCo execution, per method");
  tog->add_option("--lib", a.lib, "Library (its --split objects are the novel ones)")->required();
  add_models_option(tog, a.models, "togt/ and togs/ (togs-<name>/ for another --gripper)");
  add_gripper_option(tog, a.gripper);
  tog->add_option("--out", a.out, "Output directory")->required();
  tog->add_option("--split", a.split, "Library split");
  tog->add_option("--max-per-category", a.max_per_category, "Objects per category (0: all)");
  tog->add_option("--views", a.options.views, "Views per object and task")
      ->check(CLI::Range(1, 100));
  tog->add_option("--oracle-sample", a.options.oracle_sample,
                  "Feasible candidates the oracle draws per view (0: no oracle)")
      ->check(CLI::Range(0, 100000));
  tog->add_option("--trials", a.options.trials,
                  "Executions of each chosen grasp under the error model (robust figures)")
      ->check(CLI::Range(1, 1000));
  tog->add_option("--error-model", a.error_model,
                  "Execution error YAML (default: configs/execution.yaml, built in)");
  tog->add_option("--oracle-shortlist", a.options.oracle_shortlist,
                  "On-task candidates the robust oracle executes, best analytic first")
      ->check(CLI::Range(0, 100000));
  tog->add_option("--rest-height", a.options.rest_height,
                  "Knives and spoons lie on a rest this high, m (0: on the table)")
      ->check(CLI::Range(0.0, 0.5));
  tog->add_option("--flat-handles", a.flat_handles,
                  "Also the knives and spoons remade with handles this thick, flat on the "
                  "table, mm (e.g. 6,8,10)")
      ->delimiter(',')
      ->check(CLI::Range(2.0, 40.0));
  tog->add_option("--stability-weight", a.options.candidates.stability_weight,
                  "TOG-S's output made a probability before the product: its odds / W "
                  "(default: the weight its training gave positives; 1: the paper's plain product)")
      ->check(CLI::Range(1.0, 1000.0));
  tog->add_flag(
      "--study", a.study,
      "Also every view's oracle sample scored and executed: candidates.jsonl, and the view's "
      "points: views/<object>_<task>_<view>.xyz");
  tog->add_option("--ycb", a.ycb, "Folder of YCB meshes (../shared/data/ycb)");
  tog->add_option("--ycb-parts", a.ycb_parts, "Part boxes of the YCB meshes (configs/ycb.yaml)");
  tog->callback(
      [&ctx, tog] { ctx.action = [&ctx, tog] { std::cout << bench_tog(*tog, ctx, a); }; });
}

}  // namespace tograsp::cli
