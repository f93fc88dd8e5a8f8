// tograsp regions: where on an object TOG-T finds grasps suitable for a task, and TOG-S stable
// ones (the two rows of the paper's Fig. 10).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <opencv2/core.hpp>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/nets/tog_data.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/render/colour_map.hpp"
#include "tograsp/robot/select.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// Per vertex, the mean of its faces' colours (for the PLY).
std::vector<Eigen::Vector3f> vertex_colours(const geometry::Mesh& m, const std::vector<float>& v,
                                            const std::function<Eigen::Vector3f(double)>& colour) {
  std::vector<Eigen::Vector3f> sum(m.vertices.size(), Eigen::Vector3f::Zero());
  std::vector<int> n(m.vertices.size(), 0);
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) sum[m.faces[f][k]] += colour(v[f]), ++n[m.faces[f][k]];
  for (std::size_t i = 0; i < sum.size(); ++i) sum[i] /= std::max(1, n[i]);
  return sum;
}

}  // namespace

std::string object_regions(const CLI::App& cmd, const Context& ctx, const RegionArgs& a) {
  const auto reg = ctx.categories();
  if (a.object.empty() == a.lib.empty() || (!a.lib.empty() && a.id.empty()) ||
      (!a.object.empty() && a.category.empty()))
    throw InputError("regions", "inputs", "--object MESH with --category, or --lib with --id");
  std::string category = a.category;
  geometry::Mesh mesh;
  geometry::VoxelGrid grid;
  if (!a.lib.empty()) {
    const auto lib = objects::Library::open(a.lib);
    const auto& e = lib.entry(a.id);
    mesh = lib.load(e).mesh, grid = lib.load_voxels(e), category = e.category;
  } else {
    mesh = geometry::load_mesh(a.object);
    if (!a.force) objects::require_category_fit(mesh, reg.get(category, "--category"), a.object);
    grid = geometry::voxelize_solid(mesh, geometry::fit_frame(geometry::bounds(mesh)));
  }
  const auto models = robot::load_tog_models(a.models, grasp::Gripper::load(a.gripper));
  const nets::TogModel &togt = *models.togt, &togs = *models.togs;
  const int task = togt.task_index(category, a.task);
  const auto suit = nets::face_scores(togt, mesh, grid, task, a.rolls);
  const auto stable = nets::face_scores(togs, mesh, grid, -1, a.rolls);
  std::vector<float> valid(suit.size());
  double area = 0, suit_area = 0, valid_area = 0;
  for (std::size_t f = 0; f < suit.size(); ++f) {
    valid[f] = suit[f] >= 0.5f && stable[f] >= 0.5f ? 1.f : 0.f;
    const double s = geometry::face_area(mesh, f);
    area += s, suit_area += s * (suit[f] >= 0.5f), valid_area += s * valid[f];
  }
  const fs::path out(a.out);
  core::make_directories(out);
  cv::Mat pic;
  cv::vconcat(
      std::vector<cv::Mat>{
          render::face_value_picture(mesh, suit, render::suitable_colour, category,
                                     fmt::format("TOG-T {}: suitable (green)", a.task)),
          render::face_value_picture(mesh, stable, render::heat_colour, category,
                                     "TOG-S: stability (grey 0 to red 1)"),
          render::face_value_picture(mesh, valid, render::suitable_colour, category,
                                     "valid: suitable and stable (green)")},
      pic);
  core::write_png(out / "regions.png", pic);
  geometry::save_mesh(mesh, out / "suitable.ply",
                      vertex_colours(mesh, suit, render::suitable_colour));
  geometry::save_mesh(mesh, out / "stability.ply",
                      vertex_colours(mesh, stable, render::heat_colour));
  nlohmann::json j = {{"category", category},
                      {"task", a.task},
                      {"faces", suit.size()},
                      {"suitable_area", suit_area / area},
                      {"valid_area", valid_area / area}};
  std::string md = fmt::format(
      "Regions for `{}` on a {}: {:.0f} % of the surface suitable, {:.0f} % suitable and stable.\n",
      a.task, category, 100 * suit_area / area, 100 * valid_area / area);
  if (mesh.has_parts()) {
    // Against the task's parts: IoU of the suitable faces with the faces the rule allows.
    const auto rules = grasp::Rules::builtin(reg);
    const auto& rule = rules.get(reg.get(category), a.task);
    const auto b = geometry::bounds(mesh);
    double inter = 0, uni = 0;
    for (std::size_t f = 0; f < suit.size(); ++f) {
      const auto& t = mesh.faces[f];
      const Eigen::Vector3d c =
          (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
      const bool truth = rule.allows(mesh.face_parts[f], c, b.min(), b.max()), s = suit[f] >= 0.5f;
      const double w = geometry::face_area(mesh, f);
      inter += w * (truth && s), uni += w * (truth || s);
    }
    j["iou_task_part"] = uni > 0 ? inter / uni : 0;
    md += fmt::format("IoU of the suitable area with the task's parts: {:.2f}\n",
                      uni > 0 ? inter / uni : 0);
  }
  core::write_file_atomic(out / "regions.json", j.dump(1) + "\n");
  ctx.save_settings(cmd, out / "settings-regions.json");
  return md;
}

void add_regions_command(CLI::App& app, Context& ctx) {
  static RegionArgs a;
  auto* r = app.add_subcommand(
      "regions", "Task-suitable and stable regions of an object (PNG + coloured PLY)");
  r->add_option("--object", a.object, "A mesh file (with --category)");
  r->add_option("--category", a.category, "Its category");
  r->add_flag("--force", a.force, "Take a mesh whose shape is implausible for --category");
  r->add_option("--lib", a.lib, "A library (with --id): its labelled object, IoU with the parts");
  r->add_option("--id", a.id, "The object's id in --lib");
  r->add_option("--task", a.task, "Task")->required();
  add_models_option(r, a.models, "togt/ and togs/ (togs-<name>/ for another --gripper)");
  add_gripper_option(r, a.gripper);
  r->add_option("--rolls", a.rolls, "Rolls tried per surface point")->check(CLI::Range(1, 64));
  r->add_option("--out", a.out, "Output directory")->required();
  r->callback([&ctx, r] { ctx.action = [&ctx, r] { std::cout << object_regions(*r, ctx, a); }; });
}

}  // namespace tograsp::cli
