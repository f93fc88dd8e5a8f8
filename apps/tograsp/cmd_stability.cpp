// tograsp stability: physics stability labels of parallel-jaw grasps (TOG-S training data).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/objects/library.hpp"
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

}  // namespace

std::string stability_label(const CLI::App& cmd, const Context& ctx, const LabelArgs& a) {
  const Shard shard = parse_shard(a.shard);
  if (a.per_object < 1)
    throw InputError("--per-object", std::to_string(a.per_object), "at least 1");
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
    const fs::path f = out / e.category / (e.id + ".jsonl");
    if (fs::exists(f)) {
      if (!a.resume)
        throw InputError(f.string(), "", "no earlier output (use --resume to continue)");
      continue;
    }
    todo.push_back(e);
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
    core::Rng rng = core::Rng(ctx.seed).derive("stability/" + e.category + "/" + e.id);
    std::string lines;
    for (const auto& l : sim::label_candidates(lib.load(e).mesh, gripper, a.per_object, rng))
      lines += sim::to_json(l).dump() + "\n";
    core::make_directories(out / e.category);
    core::write_file_atomic(out / e.category / (e.id + ".jsonl"), lines);
    progress.tick();
  });
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The summary covers every object of this shard, labelled now or before.
  std::map<std::string, Counts> counts;
  for (const auto& e : all) {
    for (const auto& j : core::read_jsonl(out / e.category / (e.id + ".jsonl"))) {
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
  for (const auto& [name, c] : counts) {
    std::string outcomes;
    for (const auto& [k, v] : c.outcomes)
      outcomes += fmt::format("{}{} {}", outcomes.empty() ? "" : ", ", k, v);
    md += fmt::format("| {} | {} | {:.0f} % | {:.0f} % | {:.0f} % | {} | {} | {} | {} |\n", name,
                      c.n, 100.0 * c.physics / c.n, 100.0 * c.analytic / c.n,
                      100.0 * (c.both + c.neither) / c.n, c.both, c.physics - c.both,
                      c.analytic - c.both, outcomes);
  }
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
  lb->add_flag("--resume", a.resume, "Skip objects already labelled");
  add_gripper_option(lb, a.gripper);
  lb->callback(
      [&ctx, lb] { ctx.action = [&ctx, lb] { std::cout << stability_label(*lb, ctx, a); }; });
}

}  // namespace tograsp::cli
