// tograsp stability: physics stability labels of parallel-jaw grasps (TOG-S training data).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/dataset/points_png.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/nets/tog_data.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/sim/execution.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// Per category: candidates, stable by MuJoCo, stable by the analytic test, both, neither.
struct Counts {
  int n = 0, physics = 0, analytic = 0, both = 0, neither = 0;
  std::map<std::string, int> outcomes;
};

// "held 12, slipped 3, …" of a category's MuJoCo outcomes.
std::string outcome_list(const Counts& c) {
  std::string out;
  for (const auto& [k, v] : c.outcomes)
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", k, v);
  return out;
}

// One object's labels in a label folder; an object counts as done (--resume) once they exist.
fs::path labels_file(const fs::path& out, const objects::ObjectEntry& e) {
  return out / e.category / (e.id + ".jsonl");
}

// Whether `e` is still to label; one labelled already is skipped with --resume, else refused.
bool to_label(const fs::path& out, const objects::ObjectEntry& e, bool resume) {
  if (!fs::exists(labels_file(out, e))) return true;
  if (!resume)
    throw InputError(labels_file(out, e).string(), "",
                     "no earlier output (use --resume to continue)");
  return false;
}

void write_labels(const fs::path& out, const objects::ObjectEntry& e, const std::string& lines) {
  core::make_directories(out / e.category);
  core::write_file_atomic(labels_file(out, e), lines);
}

}  // namespace

std::string stability_label(const CLI::App& cmd, const Context& ctx, const LabelArgs& a) {
  const core::Shard shard = core::Shard::parse(a.shard);
  if (a.per_object < 1)
    throw InputError("--per-object", std::to_string(a.per_object), "at least 1");
  if (a.repeats < 0) throw InputError("--repeats", std::to_string(a.repeats), "at least 0");
  if (!(a.jitter_mm > 0))
    throw InputError("--jitter-mm", fmt::format("{}", a.jitter_mm), "above 0");
  sim::CandidateOptions candidates;
  candidates.repeats = a.repeats, candidates.jitter = a.jitter_mm * 1e-3;
  const auto reg = ctx.categories();
  if (!a.category.empty()) reg.get(a.category, "--category");
  const auto lib = objects::Library::open(a.lib);
  const auto gripper = grasp::Gripper::load(a.gripper);
  const fs::path out = fs::path(a.lib) / gripper.folder("stability");
  // Labels of one gripper only in a folder; its gripper.json says which.
  gripper.check_labels(out);
  std::vector<objects::ObjectEntry> todo, all;
  std::vector<std::string> all_ids, ids;
  for (const auto& e : lib.entries(a.category, a.split)) {
    all_ids.push_back(e.category + "/" + e.id);
    if (!shard.has(all_ids.back())) continue;
    all.push_back(e);
    ids.push_back(all_ids.back());
    if (to_label(out, e, a.resume)) todo.push_back(e);
  }
  if (all_ids.empty()) throw InputError(a.lib, "", "a library with objects to label");
  const std::string settings = shard.file("settings", ".json"),
                    summary = shard.file("summary", ".md");
  ctx.save_settings(cmd, out / settings);
  core::write_file_atomic(out / "gripper.json", gripper.to_json().dump(1) + "\n");
  core::Progress progress("stability label", todo.size());
  const auto t0 = std::chrono::steady_clock::now();
  core::parallel_for(todo.size(), [&](std::size_t i) {
    const auto& e = todo[i];
    std::string lines;
    for (const auto& l : sim::label_object(lib.load(e).mesh, gripper, a.per_object, ctx.seed,
                                           e.category + "/" + e.id, candidates))
      lines += sim::to_json(l).dump() + "\n";
    write_labels(out, e, lines);
    progress.tick();
  });
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The summary covers every object of this shard, labelled now or before.
  std::map<std::string, Counts> counts;
  for (const auto& e : all) {
    for (const auto& j : core::read_jsonl(labels_file(out, e))) {
      for (Counts* c : {&counts[e.category], &counts["all"]}) {
        const bool p = j.at("stable"), an = j.at("antipodal");
        ++c->n, c->physics += p, c->analytic += an, c->both += p && an, c->neither += !p && !an;
        ++c->outcomes[j.at("outcome").get<std::string>()];
      }
    }
  }
  std::string md = fmt::format(
      "Stability labels in `{}` ({} objects of shard {}/{}, {} candidates each):\n\n"
      "| category | candidates | stable (MuJoCo) | antipodal (analytic) | agreement | both | "
      "MuJoCo only | analytic only | MuJoCo outcomes |\n|---|---|---|---|---|---|---|---|---|\n",
      out.string(), all.size(), shard.index, shard.count, a.per_object);
  for (const auto& [name, c] : counts)
    md += fmt::format("| {} | {} | {:.0f} % | {:.0f} % | {:.0f} % | {} | {} | {} | {} |\n", name,
                      c.n, 100.0 * c.physics / c.n, 100.0 * c.analytic / c.n,
                      100.0 * (c.both + c.neither) / c.n, c.both, c.physics - c.both,
                      c.analytic - c.both, outcome_list(c));
  if (!todo.empty())
    md += fmt::format("\n{} labels in {:.1f} s: {:.1f} labels/s on {} threads\n",
                      todo.size() * a.per_object, seconds, todo.size() * a.per_object / seconds,
                      core::resolve_threads(0));
  core::write_file_atomic(out / summary, md);
  std::vector<std::string> files;
  for (const auto& id : ids) files.push_back(id + ".jsonl");
  core::write_part(out, "stability-label", shard.index, shard.count, ctx.shard_identity(cmd),
                   all_ids, ids, files, {"gripper.json"}, {settings, summary});
  return md;
}

namespace {

struct ViewArgs {
  std::string lib, category, split, gripper;
  std::string error_model;
  int views = 4, per_view = 50, trials = 0, max_per_category = 0;
  bool resume = false;
};

// TOG-S labels of what the robot side sees: each object placed and viewed as `bench tog` does,
// the view's grid and a sample of its feasible candidates lifted on the true mesh.
std::string stability_views(const CLI::App& cmd, const Context& ctx, const ViewArgs& a) {
  if (a.views < 1) throw InputError("--views", std::to_string(a.views), "at least 1");
  if (a.per_view < 1) throw InputError("--per-view", std::to_string(a.per_view), "at least 1");
  const auto reg = ctx.categories();
  if (!a.category.empty()) reg.get(a.category, "--category");
  const auto lib = objects::Library::open(a.lib);
  eval::ExecutionOptions o;
  o.gripper = grasp::Gripper::load(a.gripper);
  o.views = a.views, o.seed = ctx.seed;
  o.errors = sim::ErrorModel::load(a.error_model);
  const fs::path out = fs::path(a.lib) / nets::views_folder(o.gripper);
  o.gripper.check_labels(out);
  std::vector<objects::ObjectEntry> entries;
  std::map<std::string, int> per_category;
  for (const auto& e : lib.entries(a.category, a.split))
    if (a.max_per_category == 0 || per_category[e.category]++ < a.max_per_category)
      entries.push_back(e);
  if (entries.empty()) throw InputError(a.lib, "", "a library with objects to label");
  std::vector<objects::ObjectEntry> todo, views_only;
  const auto stem = [&](const objects::ObjectEntry& e, int view) {
    return (out / e.category / e.id / ("view" + std::to_string(view))).string();
  };
  for (const auto& e : entries) {
    if (to_label(out, e, a.resume)) {
      todo.push_back(e);
      continue;
    }
    // Labels kept without their views (a committed label file): the views are made again, the
    // same for the same seed, without a trial.
    for (const auto& j : core::read_jsonl(labels_file(out, e))) {
      const int v = j.at("view").get<int>();
      if (!fs::exists(stem(e, v) + ".binvox") || !fs::exists(stem(e, v) + "-points.png")) {
        views_only.push_back(e);
        break;
      }
    }
  }
  ctx.save_settings(cmd, out / "settings.json");
  core::write_file_atomic(out / "gripper.json", o.gripper.to_json().dump(1) + "\n");
  const auto write_view = [&](const objects::ObjectEntry& e, const eval::LabelledView& v) {
    core::make_directories(out / e.category / e.id);
    geometry::save_binvox(v.grid, stem(e, v.view) + ".binvox");
    // The visible points, for the fine input: what lies between the pads at the millimetre.
    dataset::write_points_png(stem(e, v.view) + "-points.png", v.points, v.normals);
  };
  for (const auto& e : views_only)
    for (const auto& v :
         eval::label_views({e.id, e.category, "procedural", lib.load(e).mesh}, o, 0))
      write_view(e, v);
  core::Progress progress("stability views", todo.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t labels = 0;
  // One object at a time: label_views runs the lift trials of a view in parallel.
  for (const auto& e : todo) {
    const eval::BenchObject ob{e.id, e.category, "procedural", lib.load(e).mesh};
    std::string lines;
    for (const auto& v : eval::label_views(ob, o, a.per_view, a.trials)) {
      write_view(e, v);
      for (const auto& l : v.labels) {
        nlohmann::json j{{"view", v.view},
                         {"grasp", grasp::to_json(l.g)},
                         {"stable", l.stable},
                         {"outcome", l.outcome},
                         {"antipodal", l.antipodal}};
        // The part each finger first meets ("" for none): precision per part (blades, bowls).
        for (const int part : l.parts)
          j["parts"].push_back(part >= 0 ? ob.mesh.part_names[static_cast<std::size_t>(part)]
                                         : std::string());
        // Robust: the share of executions under the error model that held, and the analytic
        // robust rating on the same draws.
        if (l.trials > 0)
          j["held_share"] = static_cast<double>(l.held) / l.trials, j["trials"] = l.trials,
          j["analytic"] = l.analytic;
        lines += j.dump() + "\n";
      }
      labels += v.labels.size();
    }
    write_labels(out, e, lines);  // after its grids
    progress.tick();
  }
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::map<std::string, Counts> counts;
  std::map<std::string, int> views;
  for (const auto& e : entries) {
    std::set<int> seen;
    for (const auto& j : core::read_jsonl(labels_file(out, e))) {
      seen.insert(j.at("view").get<int>());
      for (Counts* c : {&counts[e.category], &counts["all"]}) {
        ++c->n, c->physics += j.at("stable").get<bool>();
        ++c->outcomes[j.at("outcome").get<std::string>()];
      }
    }
    views[e.category] += static_cast<int>(seen.size());
    views["all"] += static_cast<int>(seen.size());
  }
  std::string md = fmt::format(
      "View stability labels in `{}` ({} objects, {} views each, up to {} candidates a view):\n\n"
      "| category | views segmented | candidates | held | outcomes |\n|---|---|---|---|---|\n",
      out.string(), entries.size(), a.views, a.per_view);
  for (const auto& [name, c] : counts)
    md += fmt::format("| {} | {} | {} | {:.0f} % | {} |\n", name, views[name], c.n,
                      100.0 * c.physics / std::max(1, c.n), outcome_list(c));
  if (!todo.empty())
    md += fmt::format("\n{} labels on {} objects in {:.1f} s\n", labels, todo.size(), seconds);
  core::write_file_atomic(out / "summary.md", md);
  return md;
}

}  // namespace

void add_stability_commands(CLI::App& app, Context& ctx) {
  CLI::App* st = app.add_subcommand("stability", "Physics stability labels of gripper grasps");
  st->require_subcommand(1);
  static LabelArgs a;
  auto* lb = st->add_subcommand(
      "label", "MuJoCo lift-and-shake and antipodal labels of random candidate grasps per object");
  lb->add_option("--lib", a.lib,
                 "Library directory (labels go to <lib>/stability/, or <lib>/stability-<name>/ "
                 "for another --gripper)")
      ->required();
  lb->add_option("--per-object", a.per_object, "Candidate grasps per object");
  lb->add_option("--category", a.category, "Only this category");
  lb->add_option("--split", a.split, "Only this split (train, val, test)");
  lb->add_option("--shard", a.shard, "Label only shard i of N (objects by a hash of their id)");
  lb->add_option("--repeats", a.repeats,
                 "Lift each candidate this many times more with the gripper moved a little; the "
                 "label's held_share is the share held (togs train learns it)");
  lb->add_option("--jitter-mm", a.jitter_mm, "Those trials' offset: normal, per axis, mm");
  lb->add_flag("--resume", a.resume, "Skip objects already labelled");
  add_gripper_option(lb, a.gripper);
  lb->callback(
      [&ctx, lb] { ctx.action = [&ctx, lb] { std::cout << stability_label(*lb, ctx, a); }; });
  static ViewArgs v;
  auto* vw = st->add_subcommand(
      "views", "Labels of what the robot side sees: bench views, their grids and candidates");
  vw->add_option("--lib", v.lib,
                 "Library directory (labels go to <lib>/stability-views/, or "
                 "<lib>/stability-views-<name>/ for another --gripper)")
      ->required();
  vw->add_option("--views", v.views, "Views per object (placed as bench tog places them)");
  vw->add_option("--per-view", v.per_view, "Feasible candidates lifted per view");
  vw->add_option("--category", v.category, "Only this category");
  vw->add_option("--split", v.split, "Only this split (train, val, test)");
  vw->add_option("--trials", v.trials,
                 "Also execute each candidate this many times under the error model: its "
                 "held_share, and the analytic robust rating on the same draws")
      ->check(CLI::Range(0, 1000));
  vw->add_option("--max-per-category", v.max_per_category,
                 "Only the first N objects of each category (0: all)")
      ->check(CLI::Range(0, 1000000));
  vw->add_option("--error-model", v.error_model,
                 "Execution error YAML (default: configs/execution.yaml, built in)");
  vw->add_flag("--resume", v.resume, "Skip objects already labelled");
  add_gripper_option(vw, v.gripper);
  vw->callback(
      [&ctx, vw] { ctx.action = [&ctx, vw] { std::cout << stability_views(*vw, ctx, v); }; });
}

}  // namespace tograsp::cli
