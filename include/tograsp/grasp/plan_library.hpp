#pragma once
// The grasp planning stage (`tograsp grasps plan`): human grasps for every object of a library
// under a task's rule, one file per object, resumable and sharded (docs/grasps.md).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "tograsp/core/parts.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::grasp {

struct PlanLibraryOptions {
  std::filesystem::path lib;
  std::filesystem::path out;    // empty: <lib>/grasps/<rule>
  std::string task;             // empty: the realistic rule, every category
  std::string category, split;  // empty: all
  core::Shard shard;            // the objects whose "<category>/<id>" falls in it
  bool resume = false;          // keep the objects already planned instead of refusing
  PlannerOptions planner;
  std::uint64_t seed = 1;
};

// Plans every object of the shard: <out>/<category>/<id>.jsonl (the grasps) and .stats.json,
// each written atomically, then the shard's completion record (core::write_part, `identity`).
// Once every input is checked and before the first object is planned, `started(out, file)`
// runs (the CLI writes its settings to <out>/<file> there). Object i's grasps come from the
// stream "grasps/<rule>/<category>/<id>" of `seed`. Returns `out`. Throws InputError for an
// unknown category or task, an empty library, an object without the parts its rule needs, and,
// without resume, an object already planned.
std::filesystem::path plan_library(
    const PlanLibraryOptions& options, const objects::CategoryRegistry& categories,
    const nlohmann::json& identity,
    const std::function<void(const std::filesystem::path& out, const std::string& settings)>&
        started = {});

}  // namespace tograsp::grasp
