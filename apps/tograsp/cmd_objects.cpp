// tograsp objects generate | import | info | voxelize | sheet
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <mutex>
#include <set>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/objects/procedural_library.hpp"
#include "tograsp/objects/sheet.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

void add_mesh_load_options(CLI::App* cmd, geometry::MeshLoadOptions& options) {
  cmd->add_option("--scale", options.scale, "Factor from file units to metres");
  cmd->add_flag("--repair", options.repair, "Drop zero-area faces instead of refusing the mesh");
}

}  // namespace

void generate(const CLI::App& cmd, const Context& ctx, const std::vector<std::string>& names,
              int count, const fs::path& out, bool resume) {
  objects::GenerateOptions o;
  o.categories = names, o.count = count, o.seed = ctx.seed, o.resume = resume;
  objects::generate_library(out, o, ctx.categories());
  ctx.save_settings(cmd, out / "settings" / "objects-generate.json");
}

namespace {

// ShapeNet, YCB and similar sets name every file alike (model_normalized.obj, textured.obj):
// the id then comes from the nearest directory with a telling name.
std::string default_id(const fs::path& file) {
  static const std::set<std::string> kGeneric = {
      "model",      "models",  "textured", "model_normalized", "mesh", "google_16k",
      "google_64k", "poisson", "tsdf"};
  fs::path p = file;
  std::string name = p.stem().string();
  while (kGeneric.count(name) && p.has_parent_path() && p.parent_path() != p) {
    p = p.parent_path();
    name = p.filename().string();
  }
  return name;
}

std::string split_by_hash(const std::string& id) {
  const auto h = core::stable_hash(id) % 10;
  return h == 0 ? "test" : h == 1 ? "val" : "train";
}

void import(const CLI::App& cmd, const Context& ctx, const std::string& category,
            const std::vector<std::string>& inputs, const fs::path& out, std::string id,
            const geometry::MeshLoadOptions& options, const std::string& split,
            objects::ImportChoices choices, const std::string& up) {
  const auto reg = ctx.categories();
  const objects::Category& cat = reg.get(category);
  if (!id.empty() && inputs.size() > 1) throw InputError("--id", id, "a single --in file");
  if (!split.empty() && split != "train" && split != "val" && split != "test") {
    throw InputError("--split", split, "train, val or test");
  }
  if (!up.empty()) choices.up = objects::parse_up_direction(up, "--up");
  // Everything is read and aligned before anything is written.
  std::vector<std::pair<std::string, objects::Imported>> done;
  for (const auto& in : inputs) {
    const std::string oid = id.empty() ? default_id(in) : id;
    done.emplace_back(oid, objects::import_mesh(in, cat, options, choices));
    const auto& ends = done.back().second.ends;
    if (!ends.cues.empty())
      spdlog::info("{}: the {}'s tip at the file's {} ({}, contrast {:.2f}{})", in, cat.name,
                   objects::axis_text(ends.tip_direction), ends.cues, ends.contrast,
                   choices.up     ? ", by --up"
                   : choices.flip ? ", then --flip"
                                  : "");
  }
  const objects::Library lib = objects::Library::create(out);
  ctx.save_settings(cmd, out / "settings" / "objects-import.json");
  for (std::size_t i = 0; i < done.size(); ++i) {
    const auto& [oid, imp] = done[i];
    const Eigen::Matrix4d t = imp.T_canonical_file.matrix();
    nlohmann::json tj = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) tj.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
    lib.add(cat, oid, split.empty() ? split_by_hash(oid) : split, imp.mesh,
            {{"source", fs::absolute(inputs[i]).string()},
             {"scale", options.scale},
             {"T_canonical_file", tj}});
    spdlog::info("imported {} as {}/{}", inputs[i], cat.name, oid);
  }
}

void info(const fs::path& lib_dir, bool list) {
  const auto lib = objects::Library::open(lib_dir);
  const auto entries = lib.entries();
  if (entries.empty()) throw InputError(lib_dir.string(), "", "a library with at least one object");
  std::map<std::string, std::map<std::string, int>> counts;
  for (const auto& e : entries) counts[e.category][e.split]++;
  std::cout << "| category | train | val | test | total |\n|---|---|---|---|---|\n";
  for (auto& [cat, c] : counts) {
    std::cout << fmt::format("| {} | {} | {} | {} | {} |\n", cat, c["train"], c["val"], c["test"],
                             c["train"] + c["val"] + c["test"]);
  }
  if (!list) return;
  std::cout << "\n| id | category | split | faces | extent (mm) | watertight | parts |\n"
               "|---|---|---|---|---|---|---|\n";
  for (const auto& e : entries) {
    const auto obj = lib.load(e);
    const Eigen::Vector3d ext = geometry::bounds(obj.mesh).sizes() * 1000.0;
    std::cout << fmt::format("| {} | {} | {} | {} | {:.0f} x {:.0f} x {:.0f} | {} | {} |\n", e.id,
                             e.category, e.split, obj.mesh.faces.size(), ext.x(), ext.y(), ext.z(),
                             geometry::is_watertight(obj.mesh) ? "yes" : "no",
                             obj.mesh.has_parts() ? obj.mesh.part_names.size() : 0);
  }
}

void voxelize(const CLI::App& cmd, const Context& ctx, const fs::path& in, const fs::path& out,
              int res, int pad, bool surface, const geometry::MeshLoadOptions& options,
              const std::string& png) {
  if (out.extension() != ".binvox") throw InputError("--out", out.string(), "a .binvox file");
  const geometry::Mesh mesh = geometry::load_mesh(in, options);
  const auto frame = geometry::fit_frame(geometry::bounds(mesh), res, pad);
  const auto grid =
      surface ? geometry::voxelize_surface(mesh, frame) : geometry::voxelize_solid(mesh, frame);
  geometry::save_binvox(grid, out);
  fs::path settings = out;
  ctx.save_settings(cmd, settings.replace_extension(".settings.json"),
                    {{"occupied", grid.count()}, {"voxel_size_m", frame.voxel_size}});
  if (!png.empty()) {
    const geometry::Mesh cubes = objects::voxel_surface_mesh(grid);
    objects::write_contact_sheet(
        {{&mesh, "", in.filename().string()}, {&cubes, "", fmt::format("{}^3 voxels", res)}}, png,
        2, 320);
  }
  std::cout << fmt::format("{} occupied voxels of {}^3, voxel {:.2f} mm\n", grid.count(), res,
                           frame.voxel_size * 1000);
}

}  // namespace

void sheet(const fs::path& lib_dir, const std::string& category, int max_per_category, int columns,
           bool voxels, const fs::path& png) {
  if (png.extension() != ".png") throw InputError("--out", png.string(), "a .png file");
  const auto lib = objects::Library::open(lib_dir);
  std::vector<objects::LibraryObject> objs;
  std::vector<geometry::Mesh> cubes;
  std::map<std::string, int> taken;
  for (const auto& e : lib.entries(category)) {
    if (max_per_category > 0 && taken[e.category]++ >= max_per_category) continue;
    objs.push_back(lib.load(e));
    if (voxels) cubes.push_back(objects::voxel_surface_mesh(lib.load_voxels(e)));
  }
  if (objs.empty()) {
    throw InputError(lib_dir.string(), category.empty() ? "" : "category " + category,
                     "a library with objects to draw");
  }
  std::vector<objects::SheetItem> items;
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const auto ext = geometry::bounds(objs[i].mesh).sizes().maxCoeff() * 1000;
    items.push_back({&objs[i].mesh, objs[i].category, fmt::format("{} {:.0f}mm", objs[i].id, ext)});
    if (voxels) items.push_back({&cubes[i], objs[i].category, objs[i].id + " voxels"});
  }
  // Ray-cast tiles, coloured like the legend.
  objects::write_contact_sheet(items, png, columns, 180, [&](std::size_t i, cv::Mat& tile) {
    const geometry::Mesh& m = *items[i].mesh;
    render::render_preview(m, objects::sheet_part_colours(m),
                           objects::sheet_view(items[i].category), tile.cols)
        .copyTo(tile);
  });
  spdlog::info("wrote {} ({} objects)", png.string(), objs.size());
}

void add_objects_commands(CLI::App& app, Context& ctx) {
  CLI::App* objects = app.add_subcommand("objects", "Object meshes: generate, import, inspect");
  objects->require_subcommand(1);

  auto* gen = objects->add_subcommand("generate", "Procedural objects with part labels");
  static std::vector<std::string> g_categories{"all"};
  static int g_count = 10;
  static std::string g_out;
  static bool g_resume = false;
  gen->add_option("--category", g_categories, "bottle, knife, spoon or all (repeatable)");
  gen->add_option("--count", g_count, "Objects per category");
  gen->add_option("--out", g_out, "Library directory")->required();
  gen->add_flag("--resume", g_resume, "Keep the objects already in the library, make the rest");
  gen->callback([&ctx, gen] {
    ctx.action = [&ctx, gen] { generate(*gen, ctx, g_categories, g_count, g_out, g_resume); };
  });

  auto* imp = objects->add_subcommand("import", "Import meshes into a category's canonical frame");
  static std::string i_category, i_out, i_id, i_split;
  static std::vector<std::string> i_inputs;
  static objects::ImportChoices i_choices;
  static std::string i_up;
  static geometry::MeshLoadOptions i_options;
  imp->add_option("--category", i_category, "Target category")->required();
  imp->add_option("--in", i_inputs, "Mesh files (OBJ, OFF, PLY, STL, glTF, ...)")->required();
  imp->add_option("--out", i_out, "Library directory")->required();
  imp->add_option("--id", i_id, "Object id (default: from the file or folder name)");
  add_mesh_load_options(imp, i_options);
  imp->add_option("--split", i_split, "train, val or test (default: by a hash of the id)");
  imp->add_flag(
      "--force", i_choices.force,
      "Import a mesh whose shape is implausible for the category (objects::category_fit)");
  auto* flip = imp->add_flag(
      "--flip", i_choices.flip,
      "Turn the aligned mesh end for end (when the category's rules chose the wrong end)");
  imp->add_option("--up", i_up,
                  "The file axis towards the tip (a bottle's cap, a knife's blade, a spoon's "
                  "bowl): +x, -x, +y, -y, +z, -z or x,y,z; decides the ends instead of the rules")
      ->excludes(flip);
  imp->callback([&ctx, imp] {
    ctx.action = [&ctx, imp] {
      import(*imp, ctx, i_category, i_inputs, i_out, i_id, i_options, i_split, i_choices, i_up);
    };
  });

  auto* inf = objects->add_subcommand("info", "Counts per category and split (Markdown)");
  static std::string n_lib;
  static bool n_list = false;
  inf->add_option("--lib", n_lib, "Library directory")->required();
  inf->add_flag("--list", n_list, "Also one row per object");
  inf->callback([&ctx] { ctx.action = [] { info(n_lib, n_list); }; });

  auto* vox = objects->add_subcommand("voxelize", "Voxelise a mesh file into a binvox grid");
  static std::string v_in, v_out, v_png;
  static int v_res = objects::kVoxelResolution, v_pad = 1;
  static bool v_surface = false;
  static geometry::MeshLoadOptions v_options;
  vox->add_option("--in", v_in, "Mesh file")->required();
  vox->add_option("--out", v_out, "Output .binvox")->required();
  vox->add_option("--res", v_res, "Grid resolution (cube)")->check(CLI::Range(2, 512));
  vox->add_option("--pad", v_pad, "Empty voxel layers around the shape")->check(CLI::Range(0, 64));
  vox->add_flag("--surface", v_surface, "Surface voxels only (default: solid fill)");
  add_mesh_load_options(vox, v_options);
  vox->add_option("--png", v_png, "Also write a picture of the mesh and its voxels");
  vox->callback([&ctx, vox] {
    ctx.action = [&ctx, vox] {
      voxelize(*vox, ctx, v_in, v_out, v_res, v_pad, v_surface, v_options, v_png);
    };
  });

  auto* sh = objects->add_subcommand("sheet", "Contact sheet PNG of a library, coloured by part");
  static std::string s_lib, s_out, s_category;
  static int s_max = 0, s_columns = 8;
  static bool s_voxels = false;
  sh->add_option("--lib", s_lib, "Library directory")->required();
  sh->add_option("--out", s_out, "Output .png")->required();
  sh->add_option("--category", s_category, "Only this category");
  sh->add_option("--max", s_max, "At most this many objects per category (0: all)");
  sh->add_option("--columns", s_columns, "Tiles per row")->check(CLI::Range(1, 64));
  sh->add_flag("--voxels", s_voxels, "Draw each object's voxel grid beside it");
  sh->callback(
      [&ctx] { ctx.action = [] { sheet(s_lib, s_category, s_max, s_columns, s_voxels, s_out); }; });
}

}  // namespace tograsp::cli
