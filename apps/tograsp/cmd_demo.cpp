// tograsp demo: every stage that exists, at small scale, with a report.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "context.hpp"
#include "tograsp/core/config.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;

namespace {

struct DemoConfig {
  int per_category = 10;
  int sheet_columns = 10;
};

DemoConfig read_demo_config(const core::Config& cfg) {
  cfg.check_keys({"objects"});
  const core::Config o = cfg.section("objects");
  o.check_keys({"per_category", "sheet_columns"});
  DemoConfig d;
  d.per_category = o.get_or("per_category", d.per_category);
  d.sheet_columns = o.get_or("sheet_columns", d.sheet_columns);
  if (d.per_category < 1) throw core::InputError(o.where("per_category"), "", "at least 1");
  if (d.sheet_columns < 1) throw core::InputError(o.where("sheet_columns"), "", "at least 1");
  return d;
}

void run_demo(const CLI::App& cmd, const Context& ctx, const fs::path& out,
              const std::string& config_file) {
  const core::Config cfg = config_file.empty()
                               ? core::Config::parse(builtin_configs::kDemo, "<builtin>/demo.yaml")
                               : core::Config::load(config_file);
  const DemoConfig demo = read_demo_config(cfg);
  ctx.save_settings(cmd, out / "settings.json", {{"config", cfg.used()}});
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path lib = out / "library";
  generate(cmd, ctx, {"all"}, demo.per_category, lib, /*resume=*/true);
  sheet(lib, "", 0, demo.sheet_columns, false, out / "objects.png");
  sheet(lib, "", 2, 4, true, out / "voxels.png");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto entries = objects::Library::open(lib).entries();
  std::string report =
      "# tograsp demo\n\nSeed " + std::to_string(ctx.seed) +
      ". Settings: `settings.json`.\n\n## Stages\n\n| stage | status |\n|---|---|\n";
  report +=
      fmt::format("| objects (generate, voxelise) | done: {} objects in `library/`, {:.1f} s |\n",
                  entries.size(), secs);
  for (const char* stage :
       {"human grasps (hand model, EigenGrasp planner)", "synthetic hand-object images",
        "HOPS network", "mining activity images", "TOG-T / TOG-S networks",
        "robot-side grasp selection"}) {
    report += fmt::format("| {} | not built yet |\n", stage);
  }
  report +=
      "\n## Objects\n\nProcedural objects coloured by part:\n\n![objects](objects.png)\n\n"
      "Meshes and their 50^3 solid voxel grids:\n\n![voxels](voxels.png)\n";
  core::write_file_atomic(out / "report.md", report);
  spdlog::info("demo finished in {:.1f} s; report: {}", secs, (out / "report.md").string());
  spdlog::warn("only the object stage is built so far; the report lists the others");
}

}  // namespace

void add_demo_command(CLI::App& app, Context& ctx) {
  auto* demo = app.add_subcommand("demo", "Run every built stage at small scale, with a report");
  static std::string out = "demo-out", config;
  demo->add_option("--out", out, "Output directory (resumable)");
  demo->add_option("--config", config, "Demo YAML (default: the built-in configs/demo.yaml)");
  demo->callback(
      [&ctx, demo] { ctx.action = [&ctx, demo] { run_demo(*demo, ctx, out, config); }; });
}

}  // namespace tograsp::cli
