#pragma once
// State shared by the subcommands: global options and the action chosen by the parser.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "tograsp/dataset/synth.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/simulate.hpp"

namespace tograsp::nets {
struct HopsEvalOptions;
}

namespace tograsp::cli {

struct Context {
  std::uint64_t seed = 1;
  int threads = 0;
  std::string log_level = "info";
  std::string categories_file;  // empty: the built-in configs/categories.yaml
  std::function<void()> action;

  objects::CategoryRegistry categories() const;
  // The settings of `command`: global options and every option of the subcommand (given or
  // default).
  nlohmann::json settings(const CLI::App& command) const;
  // What every shard of one run of `command` shares: its settings without the options that
  // differ between shards (--shard, --resume, --out, --lib, threads).
  nlohmann::json shard_identity(const CLI::App& command) const;
  // Logs the settings of `command` at debug level and writes them (atomically) to `file`:
  // global options, every option of the subcommand (given or default), plus `extra`.
  void save_settings(const CLI::App& command, const std::filesystem::path& file,
                     const nlohmann::json& extra = nlohmann::json::object()) const;
};

// The object stages, shared by their subcommands and the demo.
void generate(const CLI::App& cmd, const Context& ctx, const std::vector<std::string>& categories,
              int count, const std::filesystem::path& out, bool resume);
void sheet(const std::filesystem::path& lib, const std::string& category, int max_per_category,
           int columns, bool voxels, const std::filesystem::path& png);

// --models on `command`, by default the release models (models/MODELS.md): $TOGRASP_MODELS,
// else the source tree's models/; `holds` names the subfolders it needs.
void add_models_option(CLI::App* command, std::string& models, const std::string& holds);
// --gripper FILE (a gripper YAML; default the builtin Franka Hand, configs/gripper.yaml).
void add_gripper_option(CLI::App* command, std::string& file);
// --retrieval-temperature T (>= 0) of HOPS's shape choice, into `temperature`.
void add_retrieval_temperature_option(CLI::App* command, double& temperature);

// Number checks with one-line messages (CLI11's PositiveNumber and NonNegativeNumber print
// their range up to 1.8e308).
const CLI::Validator& positive_number();
// A trainer's last validation loss for its summary line: "0.1234", or "none" (NaN: no data).
std::string loss_text(double loss);
const CLI::Validator& non_negative_number();

// --dist-world, --dist-rank, --dist-store and --accumulate on a training command.
void add_dist_options(CLI::App* command, nets::DistOptions& dist);
// The options as given, else WORLD_SIZE, RANK, MASTER_ADDR and MASTER_PORT (accumulate kept).
// Throws InputError for malformed values.
void resolve_dist(const CLI::App& command, nets::DistOptions& dist);

struct PlanArgs {
  std::string lib, out, task, category, split, shard = "0/1";
  bool resume = false;
  grasp::PlannerOptions options;
};
// The grasp stages, shared by their subcommands and the demo.
void plan_grasps(const CLI::App& cmd, const Context& ctx, const PlanArgs& args);
void grasps_sheet(const Context& ctx, const std::filesystem::path& lib,
                  const std::filesystem::path& grasps, int per_object, int max_objects,
                  const std::filesystem::path& png);

struct SynthArgs {
  std::string lib, grasps, out, shard = "0/1";
  int count = 1000;
  bool resume = false;
  bool activity = false;  // the task-labelled activity set, from <grasps>/<task>/ on test objects
  std::string activity_split = "test";  // whose objects the activity set shows
  dataset::SynthConfig config;
  std::string backgrounds;
};
// The synthetic-image stages, shared by their subcommands and the demo.
void synth_generate(const CLI::App& cmd, const Context& ctx, SynthArgs args);
void synth_sheet(const std::filesystem::path& data, int count, const std::filesystem::path& png);

// The HOPS stages, shared by their subcommands and the demo. hops_eval writes eval.md and
// eval.json to `out` and returns the Markdown; models are "name=dir" or "dir".
std::string hops_eval(const CLI::App& cmd, const Context& ctx,
                      const std::vector<std::string>& models, nets::HopsEvalOptions options,
                      const std::string& out);
struct PredictArgs {
  std::string model, out, data, image, mask, lib, category;
  std::vector<int> hand_box, indices;
  double fov_deg = 50;
};
// Images through HOPS: dataset samples, or a user's image with a hand box and an object mask.
// Writes prediction.json ({"predictions": [...]}) and overlay.png (one tile per image).
void hops_predict(const CLI::App& cmd, const Context& ctx, const PredictArgs& args);

struct MineArgs {
  mine::MineOptions options;
  std::string models, lib, preprocess, truth, shard = "0/1";
  std::string hand = "hops";  // or "mediapipe" (real photos)
};
// Mining an activity set, shared by its subcommand and the demo; with `truth`, also eval.md.
void mine_images(const CLI::App& cmd, const Context& ctx, const MineArgs& args);

struct LabelArgs {
  std::string lib, category, split, shard = "0/1", gripper;
  int per_object = 50;
  int repeats = 0;         // more lift trials per candidate, the gripper moved a little
  double jitter_mm = 0.5;  // of those: normal offset per axis
  bool resume = false;
};
// MuJoCo and analytic stability labels into <lib>/stability/ (another gripper's into
// <lib>/stability-<name>/, with its gripper.json); returns the summary (Markdown).
std::string stability_label(const CLI::App& cmd, const Context& ctx, const LabelArgs& args);

struct TogArgs {
  std::string lib, grasps, mined, model, out, split = "test", gripper;
  int random = 16;
  int max_per_object = 30;  // TOG-T training: task grasps kept per object and task (0: all)
  bool views = false;       // TOG-S training: add the view labels of `stability views`
  bool local_crop = false;  // TOG-S training: the local view (nets::TogTrainOptions::local_crop)
  nets::TogTrainOptions train;
};
// TOG-T / TOG-S training and evaluation (eval.md, returned), shared by their subcommands and
// the demo.
void tog_train(const CLI::App& cmd, const Context& ctx, TogArgs args, nets::TogKind kind);
std::string tog_eval(const CLI::App& cmd, const Context& ctx, const TogArgs& args,
                     nets::TogKind kind);

struct RegionArgs {
  std::string object, category, lib, id, task, models, out, gripper;
  int rolls = 8;
  bool force = false;  // take an --object whose shape is implausible for --category
};
// Suitable, stability and valid regions of one object (regions.png, PLY); returns Markdown.
std::string object_regions(const CLI::App& cmd, const Context& ctx, const RegionArgs& args);

struct GraspArgs {
  std::string cloud, depth, rgb, intrinsics, task, category, models, out, robot, urdf;
  std::string roi, tag_box, tag_family = "tag36h11", gripper;
  double tag_size = 0.06;
  bool cluster = false;
  robot::CandidateOptions candidates;  // seed: from --seed
};
// What `tograsp serve` keeps between views: the TOG-T / TOG-S scorers (by models, category,
// task and gripper), and the request being answered (recorded in settings-grasp.json).
struct GraspSession {
  robot::ScorerCache scorers;
  nlohmann::json request;
};
// The robot side on one view: writes grasps.json and the pictures to args.out (as a whole);
// returns the Markdown summary. With a session, the models are loaded once per key.
std::string grasp_view(const CLI::App& cmd, const Context& ctx, const GraspArgs& args,
                       GraspSession* session = nullptr);
// A simulated view of `mesh` (canonical frame) beside a tag: rgb.png, depth.png,
// intrinsics.yaml and truth.json in `out`, written as a whole.
void write_simulated_view(const Context& ctx, const geometry::Mesh& mesh, const std::string& name,
                          const robot::SceneOptions& scene, const std::filesystem::path& out);

struct BenchArgs {
  std::string lib, models, out, split = "test", ycb, ycb_parts, gripper, error_model;
  int max_per_category = 4;          // the default benchmark: 4 per category, 8 views, <= 10 min
  std::vector<double> flat_handles;  // mm: knives and spoons remade this thick, flat on the table
  bool study = false;
  eval::ExecutionOptions options;
};
// The simulated execution benchmark: execution.md, trials.jsonl (and ycb-parts.png) in
// args.out, written as a whole; returns the Markdown table.
std::string bench_tog(const CLI::App& cmd, const Context& ctx, BenchArgs args);

void add_objects_commands(CLI::App& app, Context& ctx);
void add_hand_commands(CLI::App& app, Context& ctx);
void add_grasps_commands(CLI::App& app, Context& ctx);
void add_synth_commands(CLI::App& app, Context& ctx);
void add_hops_commands(CLI::App& app, Context& ctx);
void add_seg_commands(CLI::App& app, Context& ctx);
void add_hands_commands(CLI::App& app, Context& ctx);
void add_mine_command(CLI::App& app, Context& ctx);
void add_stability_commands(CLI::App& app, Context& ctx);
void add_tog_commands(CLI::App& app, Context& ctx);
void add_regions_command(CLI::App& app, Context& ctx);
void add_grasp_commands(CLI::App& app, Context& ctx);
void add_bench_commands(CLI::App& app, Context& ctx);
void add_merge_command(CLI::App& app, Context& ctx);
void add_demo_command(CLI::App& app, Context& ctx);

}  // namespace tograsp::cli
