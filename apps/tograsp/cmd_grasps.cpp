// tograsp grasps plan | info | sheet
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/grasp/plan_library.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/objects/sheet.hpp"
#include "tograsp/render/hand_instances.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

void plan_grasps(const CLI::App& cmd, const Context& ctx, const PlanArgs& args) {
  grasp::PlanLibraryOptions o;
  o.lib = args.lib, o.out = args.out, o.task = args.task;
  o.category = args.category, o.split = args.split;
  o.shard = core::Shard::parse(args.shard);
  o.resume = args.resume, o.planner = args.options, o.seed = ctx.seed;
  grasp::plan_library(o, ctx.categories(), ctx.shard_identity(cmd),
                      [&](const fs::path& out, const std::string& settings) {
                        ctx.save_settings(cmd, out / settings);
                      });
}

namespace {

struct LoadedGrasps {
  std::string category, id, rule;
  std::vector<grasp::HumanGrasp> grasps;
};

std::vector<LoadedGrasps> read_grasp_dir(const fs::path& dir,
                                         const objects::CategoryRegistry& reg) {
  std::vector<LoadedGrasps> out;
  for (const auto& f : grasp::grasp_files(dir)) {
    LoadedGrasps lg;
    lg.category = f.parent_path().filename().string();
    lg.id = f.stem().string();
    const auto& cat = reg.get(lg.category, f.string());
    lg.grasps = grasp::read_grasps(f, cat, &lg.rule);
    out.push_back(std::move(lg));
  }
  if (out.empty())
    throw InputError(dir.string(), "", "at least one <category>/<id>.jsonl grasp file");
  return out;
}

void info(const Context& ctx, const fs::path& dir) {
  const auto reg = ctx.categories();
  const auto all = read_grasp_dir(dir, reg);
  struct Row {
    int objects = 0, grasps = 0, contacts = 0;
    std::vector<double> eps;
    std::map<std::string, int> parts;
  };
  std::map<std::pair<std::string, std::string>, Row> rows;
  for (const auto& lg : all) {
    Row& r = rows[{lg.category, lg.rule}];
    ++r.objects;
    const auto& cat = reg.get(lg.category);
    for (const auto& g : lg.grasps) {
      ++r.grasps;
      r.contacts += static_cast<int>(g.contacts.size());
      r.eps.push_back(g.epsilon);
      for (const auto& c : g.contacts) r.parts[c.part >= 0 ? cat.parts[c.part] : "unlabelled"]++;
    }
  }
  std::cout << "| category | rule | objects | grasps | contacts / grasp | epsilon median (min-max) "
               "| contacts by part |\n"
               "|---|---|---|---|---|---|---|\n";
  for (auto& [key, r] : rows) {
    std::sort(r.eps.begin(), r.eps.end());
    std::string parts;
    for (const auto& [p, n] : r.parts)
      parts += fmt::format("{}{} {}", parts.empty() ? "" : ", ", p, n);
    std::cout << fmt::format("| {} | {} | {} | {} | {:.1f} | {} | {} |\n", key.first, key.second,
                             r.objects, r.grasps, r.grasps ? double(r.contacts) / r.grasps : 0.0,
                             r.eps.empty()
                                 ? "-"
                                 : fmt::format("{:.3f} ({:.3f}-{:.3f})", r.eps[r.eps.size() / 2],
                                               r.eps.front(), r.eps.back()),
                             parts);
  }
}

// At most `max_objects` objects per category that have grasps, with their library object.
std::vector<std::pair<const LoadedGrasps*, objects::LibraryObject>> pick_objects(
    const objects::Library& lib, const std::vector<LoadedGrasps>& all, int max_objects,
    const fs::path& dir) {
  std::vector<std::pair<const LoadedGrasps*, objects::LibraryObject>> out;
  std::map<std::string, int> shown;
  for (const auto& lg : all) {
    if (shown[lg.category] >= max_objects || lg.grasps.empty()) continue;
    ++shown[lg.category];
    const auto entries = lib.entries(lg.category);
    const auto it =
        std::find_if(entries.begin(), entries.end(), [&](const auto& e) { return e.id == lg.id; });
    if (it == entries.end()) {
      throw InputError(dir.string(), lg.category + "/" + lg.id,
                       "an object of " + lib.dir().string());
    }
    out.emplace_back(&lg, lib.load(*it));
  }
  return out;
}

}  // namespace

void grasps_sheet(const Context& ctx, const fs::path& lib_dir, const fs::path& dir, int per_object,
                  int max_objects, const fs::path& png) {
  if (png.extension() != ".png") throw InputError("--out", png.string(), "a .png file");
  const auto reg = ctx.categories();
  const auto lib = objects::Library::open(lib_dir);
  const auto all = read_grasp_dir(dir, reg);
  const hand::HandModel hand(grasp::builtin_hand_config().hand_length);
  std::vector<geometry::Mesh> scenes;
  std::vector<std::string> captions, cats;
  for (const auto& [picked, obj] : pick_objects(lib, all, max_objects, dir)) {
    const LoadedGrasps& lg = *picked;
    for (int g = 0; g < std::min<int>(per_object, lg.grasps.size()); ++g) {
      geometry::Mesh scene = obj.mesh;
      geometry::Mesh skin = hand.skin(lg.grasps[g].beta);
      geometry::transform(skin, Eigen::Affine3d(lg.grasps[g].T_object_hand.matrix()));
      const int offset = static_cast<int>(scene.vertices.size());
      const int hand_part = static_cast<int>(scene.part_names.size());
      if (!scene.has_parts()) scene.face_parts.assign(scene.faces.size(), hand_part);
      scene.part_names.push_back("hand");
      scene.vertices.insert(scene.vertices.end(), skin.vertices.begin(), skin.vertices.end());
      for (const auto& f : skin.faces)
        scene.faces.push_back(f.array() + offset), scene.face_parts.push_back(hand_part);
      scenes.push_back(std::move(scene));
      captions.push_back(fmt::format("{} {} eps {:.2f}", lg.id, lg.rule, lg.grasps[g].epsilon));
      cats.push_back(lg.category);
    }
  }
  std::vector<objects::SheetItem> items;
  for (std::size_t i = 0; i < scenes.size(); ++i)
    items.push_back({&scenes[i], cats[i], captions[i]});
  objects::write_contact_sheet(items, png, std::max(1, per_object), 220);
  spdlog::info("wrote {} ({} grasps)", png.string(), items.size());
}

// Grasps rendered with the ray caster from random viewpoints around the object: the look of
// the synthetic images to come.
void grasps_render(const Context& ctx, const fs::path& lib_dir, const fs::path& dir, int per_object,
                   int max_objects, int size, const fs::path& png) {
  if (png.extension() != ".png") throw InputError("--out", png.string(), "a .png file");
  const auto reg = ctx.categories();
  const auto lib = objects::Library::open(lib_dir);
  const auto all = read_grasp_dir(dir, reg);
  const hand::HandModel model(grasp::builtin_hand_config().hand_length);
  static const Eigen::Vector3f kPartColours[] = {
      {0.15f, 0.35f, 0.75f}, {0.9f, 0.55f, 0.1f}, {0.2f, 0.65f, 0.25f}, {0.8f, 0.15f, 0.15f}};
  core::Rng root(ctx.seed);
  std::vector<cv::Mat> tiles;
  for (const auto& [picked, obj] : pick_objects(lib, all, max_objects, dir)) {
    const LoadedGrasps& lg = *picked;
    render::Scene scene;
    render::Appearance look{{}, 0.15f, core::stable_hash(lg.id)};
    for (std::size_t p = 0; p < std::max<std::size_t>(1, obj.mesh.part_names.size()); ++p) {
      look.part_colours.push_back(kPartColours[p % 4]);
    }
    const int object =
        scene.add_instance(scene.add_mesh(obj.mesh, look), geometry::Pose::Identity(), 1);
    (void)object;
    const auto hand = render::add_hand(scene, model, {{{0.93f, 0.76f, 0.64f}}, 0.0f, 0}, 2);
    core::Rng rng = root.derive("render/" + lg.category + "/" + lg.id);
    for (int g = 0; g < std::min<int>(per_object, static_cast<int>(lg.grasps.size())); ++g) {
      const auto& grasp = lg.grasps[g];
      render::pose_hand(scene, hand, model, grasp.T_object_hand, grasp.beta);
      scene.commit();
      // A viewpoint 0.5 m away on the hand's side of the object, looking at the object centre.
      const Eigen::Vector3d centre = geometry::bounds(obj.mesh).center();
      Eigen::Vector3d eye_dir =
          -grasp.T_object_hand.linear().col(2) +
          Eigen::Vector3d(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
      eye_dir.normalize();
      Eigen::Matrix3d r;
      r.col(2) = -eye_dir;
      r.col(0) = r.col(2).unitOrthogonal();
      r.col(1) = r.col(2).cross(r.col(0));
      render::Camera cam = render::Camera::with_fov(size, size, 45 * M_PI / 180);
      cam.T_world_camera = geometry::make_pose(r, centre + 0.5 * eye_dir);
      render::RenderOptions opt;
      opt.lights = {{(eye_dir + Eigen::Vector3d(0.3, 0.4, 0.2)).normalized(), 0.7f}};
      tiles.push_back(scene.render(cam, opt).rgb);
    }
  }
  if (tiles.empty()) throw InputError(dir.string(), "", "grasps to render");
  core::write_png(png, core::tile_grid(tiles, per_object));
  spdlog::info("wrote {} ({} renders)", png.string(), tiles.size());
}

void add_grasps_commands(CLI::App& app, Context& ctx) {
  CLI::App* grasps = app.add_subcommand("grasps", "Human grasps: plan, inspect, draw");
  grasps->require_subcommand(1);
  static PlanArgs a;
  auto* pl = grasps->add_subcommand("plan", "EigenGrasp annealing planner over a library");
  pl->add_option("--lib", a.lib, "Library directory")->required();
  pl->add_option("--task", a.task, "Plan with this task's rule (default: the realistic rule)");
  pl->add_option("--category", a.category, "Only this category");
  pl->add_option("--split", a.split, "Only this split (train, val, test)");
  pl->add_option("--out", a.out, "Output directory (default: <lib>/grasps/<rule>)");
  pl->add_option("--per-object", a.options.per_object, "Grasps to keep per object");
  pl->add_option("--max-attempts", a.options.max_attempts, "Annealing runs per object at most")
      ->check(positive_number());
  pl->add_option("--steps", a.options.steps, "Annealing steps per run")->check(positive_number());
  pl->add_option("--shard", a.shard, "Plan only shard i of N (objects by a hash of their id)");
  pl->add_flag("--resume", a.resume, "Skip objects already planned");
  pl->callback([&ctx, pl] { ctx.action = [&ctx, pl] { plan_grasps(*pl, ctx, a); }; });

  static std::string dir, lib, png;
  static int per_object = 4, max_objects = 2;
  auto* inf = grasps->add_subcommand("info", "Counts, quality and touched parts (Markdown)");
  inf->add_option("--grasps", dir, "Grasp directory")->required();
  inf->callback([&ctx] { ctx.action = [&ctx] { info(ctx, dir); }; });
  auto* sh =
      grasps->add_subcommand("sheet", "Picture of grasps: hand skin on the object, parts coloured");
  sh->add_option("--lib", lib, "Library directory")->required();
  sh->add_option("--grasps", dir, "Grasp directory")->required();
  sh->add_option("--out", png, "Output .png")->required();
  sh->add_option("--per-object", per_object, "Grasps per object")->check(CLI::Range(1, 16));
  sh->add_option("--max-objects", max_objects, "Objects per category")->check(CLI::Range(1, 64));
  static int size = 192;
  auto* rd = grasps->add_subcommand(
      "render", "Grasps ray-cast from random viewpoints (a preview of the synthetic images)");
  rd->add_option("--lib", lib, "Library directory")->required();
  rd->add_option("--grasps", dir, "Grasp directory")->required();
  rd->add_option("--out", png, "Output .png")->required();
  rd->add_option("--per-object", per_object, "Grasps per object")->check(CLI::Range(1, 16));
  rd->add_option("--max-objects", max_objects, "Objects per category")->check(CLI::Range(1, 64));
  rd->add_option("--size", size, "Tile size in pixels")->check(CLI::Range(16, 2048));
  rd->callback([&ctx] {
    ctx.action = [&ctx] { grasps_render(ctx, lib, dir, per_object, max_objects, size, png); };
  });
  sh->callback([&ctx] {
    ctx.action = [&ctx] { grasps_sheet(ctx, lib, dir, per_object, max_objects, png); };
  });
}

}  // namespace tograsp::cli
