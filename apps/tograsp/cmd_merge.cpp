// tograsp merge: the N shards of a sharded stage into one output (docs/scale.md).
#include <fmt/format.h>

#include <iostream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/dataset/writer.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;

void add_merge_command(CLI::App& app, Context& ctx) {
  static std::vector<std::string> parts;
  static std::string out;
  auto* m = app.add_subcommand(
      "merge",
      "Check the shards of grasps plan, synth generate, stability label or mine and merge them");
  m->add_option("parts", parts, "The folders the shards wrote (one folder if they shared it)")
      ->required();
  m->add_option("--out", out, "A new folder (default: the one folder given, checked in place)");
  m->callback([&ctx] {
    ctx.action = [&ctx] {
      const std::vector<fs::path> dirs(parts.begin(), parts.end());
      if (out.empty() && dirs.size() > 1)
        throw core::InputError("--out", "", "a new folder to merge several part folders into");
      const fs::path target = out.empty() ? dirs.front() : fs::path(out);
      const auto reg = ctx.categories();
      const auto r = core::merge_parts(
          dirs, target, [&](const fs::path& dir, const std::string& stage, std::size_t items) {
            if (stage == "mine") mine::finish(dir, static_cast<int>(items), reg);
            if (stage == "synth-generate" && dataset::read_manifest(dir).at("kind") == "activity" &&
                !dataset::finish_activity(dir))
              throw core::InputError(dir.string(), "shards", "every shard of the activity set");
          });
      std::cout << fmt::format("{} shards of {} ({} items) {} {}\n", r.count, r.stage, r.items,
                               r.in_place ? "complete in" : "merged into", target.string());
    };
  });
}

}  // namespace tograsp::cli
