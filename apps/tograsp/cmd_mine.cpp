// tograsp mine: task-oriented human grasps from an activity image set.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/mine/evaluate.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/objects/procedural_library.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

void mine_images(const CLI::App& cmd, const Context& ctx, const MineArgs& a) {
  mine::MineOptions o = a.options;
  const core::Shard shard = core::Shard::parse(a.shard);
  o.shard_index = shard.index, o.shard_count = shard.count;
  const fs::path models(a.models);
  mine::use_models(o, models, a.hand, a.preprocess);
  const auto reg = ctx.categories();
  // The release HOPS's own library is made, in seconds, when the models folder lacks it.
  o.library = a.lib.empty() ? objects::release_library(models, reg) : fs::path(a.lib);
  if (!fs::is_directory(o.library)) throw InputError(o.library.string(), "--lib", "a mesh library");
  const auto s = mine::mine(o, reg);
  ctx.save_settings(cmd, o.out / shard.file("settings", ".json"));
  spdlog::info("mine: {} images in {} chunks; {} written, {} kept from earlier runs", s.images,
               s.chunks, s.chunks_written, s.chunks_skipped);
  if (!s.complete) return;
  spdlog::info("mine: {} mined, {} rejected; wrote {}", s.mined, s.rejected,
               (o.out / "summary.md").string());
  if (a.truth.empty()) return;
  const auto rows =
      mine::evaluate_mining(o.out, a.truth, o.library, reg, grasp::Rules::builtin(reg));
  const std::string md = fmt::format(
      "Mined grasps of `{}` against `{}` (contacts on the true mesh; errors up to the "
      "category's symmetry, over grasps of the right category):\n\n{}",
      o.out.string(), a.truth, mine::evaluation_markdown(rows));
  nlohmann::json j = nlohmann::json::array();
  for (const auto& e : rows) {
    j.push_back({{"category", e.category},
                 {"task", e.task},
                 {"images", e.images},
                 {"mined", e.mined},
                 {"wrong_category", e.wrong_category},
                 {"on_part", e.on_part},
                 {"part_area", e.part_area},
                 {"position_mm", e.position_mm},
                 {"normal_deg", e.normal_deg},
                 {"roll_deg", e.roll_deg},
                 {"offset_mm", e.offset_mm}});
  }
  core::write_file_atomic(o.out / "eval.md", md);
  core::write_file_atomic(o.out / "eval.json", j.dump(1) + "\n");
  std::cout << md;
}

void add_mine_command(CLI::App& app, Context& ctx) {
  static MineArgs a;
  auto* m = app.add_subcommand(
      "mine", "Task-oriented human grasps from an activity image set (per category and task)");
  m->add_option("--images", a.options.images, "Folder the label file's image paths start from")
      ->required();
  m->add_option("--labels", a.options.labels, "Label file: '<image> <grasp type> <task>' lines")
      ->required();
  add_models_option(m, a.models,
                    "hops/ (HOPS), seg/ or preprocess.yaml (pre-processing), library/ (meshes, "
                    "unless --lib)");
  m->add_option("--out", a.options.out, "Output directory")->required();
  m->add_option("--lib", a.lib, "Mesh library to retrieve from (default <models>/library)");
  m->add_option("--preprocess", a.preprocess,
                "Segmentation model folder or ONNX description (default from --models)");
  m->add_option("--hand", a.hand,
                "hops: HOPS's hand, masks from --preprocess (renders); mediapipe: MediaPipe "
                "Hands' hand (<models>/mediapipe) fitted with our hand and given to HOPS's object "
                "branch, the object grown from it, the category from the task (real photos; "
                "docs/hands.md)")
      ->capture_default_str();
  m->add_option("--truth", a.truth,
                "Ground truth (an activity set's ground_truth.jsonl): evaluate into eval.md");
  m->add_option("--fov", a.options.fov_deg, "Horizontal field of view of the images (degrees)");
  add_retrieval_temperature_option(m, a.options.retrieval_temperature);
  m->add_option("--min-probability", a.options.min_probability,
                "Reject retrievals less probable than this");
  m->add_option("--max-offset", a.options.max_offset,
                "Reject palms farther than this from the retrieved mesh (metres)");
  static bool no_contact_depth = false;
  static std::vector<std::string> turn_ends = {"knife"}, image_ends = {"knife"};
  m->add_flag("--no-contact-depth", no_contact_depth,
              "Keep HOPS's hand depth (default: settle it where the hand touches the mesh)");
  m->add_option("--turn-ends", turn_ends,
                "Categories whose ends the hand decides: the object is turned end for end where "
                "the hand then touches it better ('none': keep HOPS's orientation)")
      ->delimiter(',');
  m->add_option("--image-ends", image_ends,
                "Categories whose ends the image decides, from the segmentation's tip classes, "
                "where the segmentation has tip classes, before --turn-ends ('none': no "
                "category)")
      ->delimiter(',');
  m->add_option("--overlays", a.options.overlay_every,
                "An overlay PNG (masks, mesh, hand, outcome) for every n-th image (0: none)");
  m->add_option("--chunk", a.options.chunk, "Images per chunk (the unit of --resume and --shard)");
  m->add_option("--shard", a.shard, "Mine only the chunks k with k % N == i");
  m->add_flag("--resume", a.options.resume, "Keep the chunks already written");
  m->callback([&ctx, m] {
    ctx.action = [&ctx, m] {
      a.options.contact_depth = !no_contact_depth;
      const auto categories = [&](const std::vector<std::string>& names, const char* option) {
        std::set<std::string> out;
        for (const auto& c : names) {
          if (c == "none") continue;
          ctx.categories().get(c, option);
          out.insert(c);
        }
        return out;
      };
      a.options.turn_ends = categories(turn_ends, "--turn-ends");
      a.options.image_ends = categories(image_ends, "--image-ends");
      mine_images(*m, ctx, a);
    };
  });
}

}  // namespace tograsp::cli
