#include "tograsp/grasp/plan_library.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::grasp {

namespace fs = std::filesystem;
using core::InputError;

fs::path plan_library(const PlanLibraryOptions& args, const objects::CategoryRegistry& reg,
                      const nlohmann::json& identity,
                      const std::function<void(const fs::path&, const std::string&)>& started) {
  const auto rules = Rules::builtin(reg);
  const auto hand_cfg = builtin_hand_config();
  const hand::HandModel hand(hand_cfg.hand_length);
  const core::Shard& shard = args.shard;
  if (args.planner.per_object < 1)
    throw InputError("--per-object", std::to_string(args.planner.per_object), "at least 1");
  const auto lib = objects::Library::open(args.lib);
  if (!args.category.empty()) reg.get(args.category);
  // With a task, only the categories that have it; an unknown task is an error.
  std::vector<objects::ObjectEntry> todo;
  std::vector<std::string> all_ids, ids;
  bool task_known = args.task.empty();
  for (const auto& e : lib.entries(args.category, args.split)) {
    const auto& cat = reg.get(e.category, (args.lib / e.category).string());
    if (!args.task.empty() &&
        std::find(cat.tasks.begin(), cat.tasks.end(), args.task) == cat.tasks.end())
      continue;
    task_known = true;
    all_ids.push_back(e.category + "/" + e.id);
    if (shard.has(all_ids.back())) todo.push_back(e), ids.push_back(all_ids.back());
  }
  if (!task_known) {
    if (!args.category.empty()) rules.get(reg.get(args.category), args.task);
    throw InputError("--task", "'" + args.task + "'",
                     "a task of a category in the library (see categories.yaml)");
  }
  if (lib.entries(args.category, args.split).empty()) {
    throw InputError(args.lib.string(), "", "a library with objects to plan for");
  }
  const std::string rule_name = args.task.empty() ? kRealistic : args.task;
  const fs::path out = args.out.empty() ? args.lib / "grasps" / rule_name : args.out;
  auto file_of = [&](const objects::ObjectEntry& e) {
    return out / e.category / (e.id + ".jsonl");
  };
  std::vector<objects::ObjectEntry> jobs;
  for (const auto& e : todo) {
    if (fs::exists(file_of(e))) {
      if (!args.resume)
        throw InputError(file_of(e).string(), "", "no earlier output (use --resume to continue)");
      continue;
    }
    jobs.push_back(e);
  }
  // Everything that can be refused is checked before anything is written.
  for (const auto& e : jobs) {
    const auto& rule = rules.get(reg.get(e.category), args.task);
    const bool restricts =
        std::find(rule.allowed.begin(), rule.allowed.end(), false) != rule.allowed.end();
    if (restricts && !lib.load(e).mesh.has_parts()) {
      throw InputError(e.category + "/" + e.id, "part labels",
                       "a labelled object (the " + rule.name + " rule restricts parts)");
    }
  }
  const std::string settings = shard.file("settings", ".json");
  if (started) started(out, settings);
  spdlog::info("planning {} grasps per object for {} objects ({} rule, {} done before)",
               args.planner.per_object, jobs.size(), rule_name, todo.size() - jobs.size());
  const core::Rng root(args.seed);
  core::Progress progress("grasps plan", jobs.size());
  core::parallel_for(jobs.size(), [&](std::size_t i) {
    const auto& e = jobs[i];
    const auto& cat = reg.get(e.category);
    const auto obj = lib.load(e);
    const GraspPlanner planner(obj.mesh, e.category + "/" + e.id, cat, rules.get(cat, args.task),
                               hand, hand_cfg.eigengrasps, args.planner);
    core::Rng rng = root.derive("grasps/" + rule_name + "/" + e.category + "/" + e.id);
    PlanStats stats;
    const auto t0 = std::chrono::steady_clock::now();
    const auto grasps = planner.plan(rng, &stats);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string text;
    for (const auto& g : grasps) {
      nlohmann::json j = grasp_to_json(g, cat);
      j["object"] = e.id;
      j["category"] = e.category;
      j["rule"] = rule_name;
      j["seed"] = args.seed;
      text += j.dump() + "\n";
    }
    core::write_file_atomic(file_of(e), text);
    nlohmann::json summary = {{"object", e.id},
                              {"category", e.category},
                              {"rule", rule_name},
                              {"accepted", stats.accepted},
                              {"attempts", stats.attempts},
                              {"rejected",
                               {{"few_contacts", stats.few_contacts},
                                {"penetration", stats.penetrating},
                                {"rule", stats.rule},
                                {"no_force_closure", stats.no_closure},
                                {"similar", stats.similar}}},
                              {"seconds", secs}};
    fs::path stats_file = file_of(e);
    core::write_file_atomic(stats_file.replace_extension(".stats.json"), summary.dump(1) + "\n");
    if (static_cast<int>(grasps.size()) < args.planner.per_object) {
      spdlog::warn("{}/{}: {} of {} grasps after {} attempts", e.category, e.id, grasps.size(),
                   args.planner.per_object, stats.attempts);
    }
    progress.tick();
  });
  std::vector<std::string> files, logs{settings};
  for (const auto& id : ids) files.push_back(id + ".jsonl"), logs.push_back(id + ".stats.json");
  core::write_part(out, "grasps-plan", shard.index, shard.count, identity, all_ids, ids, files, {},
                   logs);
  return out;
}

}  // namespace tograsp::grasp
