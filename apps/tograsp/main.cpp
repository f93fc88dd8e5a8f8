// tograsp: task-oriented grasping from human activity images. One subcommand per stage.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/log.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/nets/runtime.hpp"

namespace tograsp::cli {

void add_models_option(CLI::App* command, std::string& models, const std::string& holds) {
  const char* env = std::getenv("TOGRASP_MODELS");
  models = env && *env ? env : TOGRASP_MODELS_DIR;
  command
      ->add_option("--models", models,
                   "Models folder with " + holds + " (default: the release models)")
      ->capture_default_str();
}

void add_gripper_option(CLI::App* command, std::string& file) {
  command->add_option("--gripper", file,
                      "Gripper YAML (default: the Franka Hand, configs/gripper.yaml; "
                      "configs/gripper-robotiq-2f-140.yaml for a wide one)");
}

void add_retrieval_temperature_option(CLI::App* command, double& temperature) {
  command
      ->add_option("--retrieval-temperature", temperature,
                   "Choose the shape of the highest expected F1 under softmax(logits / T); 0: the "
                   "highest logit (the paper's)")
      ->capture_default_str()
      ->check(non_negative_number());
}

std::string loss_text(double loss) {
  return std::isfinite(loss) ? fmt::format("{:.4f}", loss) : "none";
}

namespace {
// The --help text of `command` (path: its words; empty for the root) and of every command
// under it, each record "path\ntext" ended by an ASCII record separator: embed_help.cmake
// builds them into the launcher, which then answers `tograsp [<command>] --help` without
// loading the libraries this executable needs.
void print_help_records(CLI::App& app, const CLI::App& command, const std::string& path) {
  app.clear();
  try {
    app.parse(path.empty() ? "--help" : path + " --help", false);
  } catch (const CLI::CallForHelp&) {
  }
  std::cout << path << '\n' << app.help() << '\x1e';
  for (const CLI::App* sub : command.get_subcommands([](const CLI::App*) { return true; }))
    print_help_records(app, *sub, path.empty() ? sub->get_name() : path + " " + sub->get_name());
}

CLI::Validator number_check(bool (*ok)(double), const std::string& expected,
                            const std::string& name) {
  return CLI::Validator(
      [ok, expected](std::string& s) -> std::string {
        double v = 0;
        return CLI::detail::lexical_cast(s, v) && ok(v) ? "" : s + ": expected " + expected;
      },
      name);
}
}  // namespace

const CLI::Validator& positive_number() {
  static const CLI::Validator v = number_check([](double x) { return x > 0 && std::isfinite(x); },
                                               "a positive number", "POSITIVE");
  return v;
}

const CLI::Validator& non_negative_number() {
  static const CLI::Validator v = number_check([](double x) { return x >= 0 && std::isfinite(x); },
                                               "a number >= 0", "NON-NEGATIVE");
  return v;
}

objects::CategoryRegistry Context::categories() const {
  return categories_file.empty() ? objects::CategoryRegistry::builtin()
                                 : objects::CategoryRegistry::load(categories_file);
}

nlohmann::json Context::settings(const CLI::App& command) const {
  nlohmann::json options = nlohmann::json::object();
  for (const CLI::Option* opt : command.get_options()) {
    if (opt->get_lnames().empty() || opt->get_lnames()[0] == "help") continue;
    const auto& results = opt->results();
    // One value is stored as a string whether given or default, so that shards compare alike.
    options[opt->get_lnames()[0]] = results.empty()       ? nlohmann::json(opt->get_default_str())
                                    : results.size() == 1 ? nlohmann::json(results.front())
                                                          : nlohmann::json(results);
  }
  return {{"command", command.get_name()},
          {"seed", seed},
          {"threads", core::default_threads()},
          {"categories", categories_file.empty() ? "<builtin>" : categories_file},
          {"options", options}};
}

void add_dist_options(CLI::App* command, nets::DistOptions& dist) {
  command->add_option("--dist-world", dist.world,
                      "Data-parallel processes (default: WORLD_SIZE, else 1)");
  command->add_option("--dist-rank", dist.rank, "This process's rank (default: RANK)");
  command->add_option("--dist-store", dist.store,
                      "host:port of rank 0's store (default: MASTER_ADDR:MASTER_PORT)");
  command->add_option("--accumulate", dist.accumulate,
                      "Shares per rank of each batch, gradients summed (the memory of a smaller "
                      "batch; 2 ranks = 1 process with --accumulate 2)");
}

void resolve_dist(const CLI::App& command, nets::DistOptions& dist) {
  if (command.count("--dist-world") == 0) {
    const int accumulate = dist.accumulate;
    dist = nets::DistOptions::from_env();
    dist.accumulate = accumulate;
  }
  dist.check();
}

nlohmann::json Context::shard_identity(const CLI::App& command) const {
  nlohmann::json s = settings(command);
  s.erase("threads");
  for (const char* key : {"shard", "resume", "out", "lib"}) s["options"].erase(key);
  return s;
}

void Context::save_settings(const CLI::App& command, const std::filesystem::path& file,
                            const nlohmann::json& extra) const {
  nlohmann::json s = settings(command);
  s.update(extra);
  const std::string text = s.dump(2);
  spdlog::debug("settings of '{}': {}", command.get_name(), text);
  core::write_file_atomic(file, text + "\n");
}

}  // namespace tograsp::cli

int main(int argc, char** argv) {
  using namespace tograsp;
  cli::Context ctx;
  CLI::App app{"tograsp: task-oriented grasping learned from human activity images", "tograsp"};
  app.set_version_flag("--version", "tograsp " TOGRASP_VERSION);
  app.require_subcommand(1);
  app.fallthrough();
  app.option_defaults()->always_capture_default();
  app.add_option("--seed", ctx.seed, "Seed of every random choice (same seed, same output)");
  app.add_option("--threads", ctx.threads, "Worker threads, LibTorch's included (0: all cores)")
      ->check(cli::non_negative_number());
  app.add_option("--log-level", ctx.log_level, "trace, debug, info, warn, error or off");
  app.add_option("--categories", ctx.categories_file,
                 "Categories YAML (default: the built-in configs/categories.yaml)");
  cli::add_objects_commands(app, ctx);
  cli::add_hand_commands(app, ctx);
  cli::add_grasps_commands(app, ctx);
  cli::add_synth_commands(app, ctx);
  cli::add_hops_commands(app, ctx);
  cli::add_seg_commands(app, ctx);
  cli::add_hands_commands(app, ctx);
  cli::add_mine_command(app, ctx);
  cli::add_stability_commands(app, ctx);
  cli::add_tog_commands(app, ctx);
  cli::add_regions_command(app, ctx);
  cli::add_grasp_commands(app, ctx);
  cli::add_bench_commands(app, ctx);
  cli::add_merge_command(app, ctx);
  cli::add_demo_command(app, ctx);
  if (argc == 2 && std::string(argv[1]) == "--help-records") {  // for the build only
    cli::print_help_records(app, app, "");
    return 0;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "tograsp: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    core::init_logging(ctx.log_level);
    core::set_default_threads(ctx.threads);
    nets::set_threads(ctx.threads);
    if (nets::slow_blas_in_use()) {
      spdlog::warn(
          "LibTorch calls a slow BLAS ('{}'): training and inference will be slow; "
          "install libopenblas0-openmp (scripts/install-deps.sh)",
          nets::blas_library());
    }
    if (ctx.action) ctx.action();
  } catch (const core::InputError& e) {
    std::cerr << "tograsp: error: " << e.what() << "\n";
    return 2;
  } catch (const core::IoError& e) {
    std::cerr << "tograsp: error: " << e.what() << "\n";
    return 3;
  } catch (const std::filesystem::filesystem_error& e) {  // a call not wrapped in core's helpers
    std::cerr << "tograsp: error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "tograsp: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
