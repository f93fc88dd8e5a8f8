// tograsp grasp: the robot side on one RGB-D view (docs/robot.md); tograsp view simulate: a
// rendered view of a table, a tag and an object to try it on.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <map>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/robot/pipeline.hpp"
#include "tograsp/robot/report.hpp"
#include "tograsp/robot/simulate.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

std::string grasp_view(const CLI::App& cmd, const Context& ctx, const GraspArgs& a,
                       GraspSession* session) {
  std::vector<std::pair<std::string, double>> seconds;
  core::LapTimer timer(seconds);
  const auto reg = ctx.categories();
  reg.category_of_task(a.task, a.category);
  if (a.cloud.empty() == (a.depth.empty() && a.rgb.empty()))
    throw InputError("grasp", "inputs", "--cloud FILE, or --depth FILE with --rgb FILE");
  if (a.cloud.empty() && (a.depth.empty() || a.rgb.empty() || a.intrinsics.empty()))
    throw InputError("grasp", "--depth, --rgb, --intrinsics", "all three together");
  if (!a.roi.empty() && a.cluster) throw InputError("grasp", "--roi, --cluster", "one of them");
  robot::GraspRequest rq;
  rq.task = a.task, rq.category = a.category, rq.cluster = a.cluster;
  if (!a.roi.empty()) rq.roi = robot::parse_box(a.roi, "--roi");
  if (!a.tag_box.empty()) rq.tag_box = robot::parse_box(a.tag_box, "--tag-box");
  rq.tag_family = a.tag_family, rq.tag_size = a.tag_size;
  rq.candidates = a.candidates;
  rq.candidates.seed = ctx.seed;
  std::optional<robot::Intrinsics> k;
  if (!a.intrinsics.empty()) k = robot::load_intrinsics(a.intrinsics);
  const robot::View view = a.cloud.empty() ? robot::load_depth(a.depth, a.rgb, *k)
                                           : robot::load_cloud(a.cloud, k ? &*k : nullptr);
  const std::string source = a.cloud.empty() ? a.depth + " + " + a.rgb : a.cloud;
  robot::RobotConfig robot;
  if (!a.robot.empty()) robot = robot::RobotConfig::load(a.robot);
  std::unique_ptr<robot::ArmIk> ik;
  if (!a.urdf.empty()) robot.urdf = a.urdf;
  if (!robot.urdf.empty()) {
    if (robot.base_link.empty() || robot.tip_link.empty())
      throw InputError(a.robot.empty() ? "--urdf" : a.robot, "base_link, tip_link",
                       "the chain's links (in --robot)");
    ik = std::make_unique<robot::ArmIk>(robot.urdf, robot.base_link, robot.tip_link);
  }
  timer.lap("load view");
  const auto gripper = grasp::Gripper::load(a.gripper);
  auto scorer_for = [&](const std::string& category) {
    return session ? session->scorers.scorer(a.models, category, a.task, gripper)
                   : robot::tog_scorer(a.models, category, a.task, gripper);
  };
  auto outcome = robot::grasp_in_view(view, rq, reg, gripper, robot, ik.get(), scorer_for, source);
  auto& sel = outcome.selection;
  sel.seconds.insert(sel.seconds.begin(), seconds.begin(), seconds.end());
  const robot::GraspRun run{outcome.category, a.task,           source,        outcome.found_by,
                            outcome.tag,      outcome.clusters, outcome.choice};
  const auto& seg = outcome.segmentation;
  std::string md;
  core::write_dir_atomic(a.out, [&](const fs::path& tmp) {
    md = robot::write_selection(tmp, view, seg, sel, gripper, run);
    ctx.save_settings(
        cmd, tmp / "settings-grasp.json",
        session ? nlohmann::json{{"request", session->request}} : nlohmann::json::object());
  });
  double total = 0;
  std::string split;
  for (const auto& [stage, s] : sel.seconds) {
    total += s;
    split += fmt::format(" {} {:.3f}", stage, s);
  }
  spdlog::info("{} s per view:{}", fmt::format("{:.3f}", total), split);
  if (sel.top.empty())
    spdlog::warn("no grasp passed every filter (counts in {}/grasps.json)", a.out);
  return md;
}

void write_simulated_view(const Context& ctx, const geometry::Mesh& mesh, const std::string& name,
                          const robot::SceneOptions& scene, const fs::path& out) {
  const auto sim = robot::simulate_view(mesh, scene, ctx.seed);
  core::write_dir_atomic(out, [&](const fs::path& tmp) {
    core::write_png(tmp / "rgb.png", sim.view.rgb);
    robot::save_depth_png(sim.view, tmp / "depth.png");
    robot::save_intrinsics({sim.view.camera, 1e-3}, tmp / "intrinsics.yaml");
    const nlohmann::json truth = {
        {"object", name},
        {"tag", {{"family", scene.family}, {"id", scene.tag_id}, {"size", scene.tag_size}}},
        {"T_camera_tag", geometry::pose_to_json(sim.T_camera_tag)},
        {"T_camera_object", geometry::pose_to_json(sim.T_camera_object)},
        {"table_plane_camera", {sim.table[0], sim.table[1], sim.table[2], sim.table[3]}}};
    core::write_file_atomic(tmp / "truth.json", truth.dump(1) + "\n");
  });
}

namespace {

struct SimulateArgs {
  std::string object, lib, id, out;
  robot::SceneOptions scene;
};

void simulate(const Context& ctx, const SimulateArgs& a) {
  if (a.object.empty() == a.lib.empty() || (!a.lib.empty() && a.id.empty()))
    throw InputError("view simulate", "inputs", "--object MESH, or --lib DIR with --id");
  geometry::Mesh mesh;
  if (!a.lib.empty()) {
    const auto lib = objects::Library::open(a.lib);
    mesh = lib.load(lib.entry(a.id)).mesh;
  } else {
    mesh = geometry::load_mesh(a.object);
  }
  write_simulated_view(ctx, mesh, a.lib.empty() ? a.object : a.lib + "/" + a.id, a.scene, a.out);
  spdlog::info("wrote {} (rgb.png, depth.png, intrinsics.yaml, truth.json)", a.out);
}

struct FigureArgs {
  std::string lib, id, part = "handle", out;
  double roll_deg = 30, offset = -0.01;
};

// g at the centre of a part's faces (its nearest surface point), drawn with the gripper.
void gripper_figure(const FigureArgs& a) {
  if (fs::path(a.out).extension() != ".png") throw InputError("--out", a.out, "a .png file");
  const auto lib = objects::Library::open(a.lib);
  const geometry::Mesh mesh = lib.load(lib.entry(a.id)).mesh;
  const auto it = std::find(mesh.part_names.begin(), mesh.part_names.end(), a.part);
  if (it == mesh.part_names.end())
    throw InputError(a.lib + "/" + a.id, "--part " + a.part, "a part of the object");
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double area = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (mesh.face_parts[f] != it - mesh.part_names.begin()) continue;
    const auto& t = mesh.faces[f];
    const double w = geometry::face_area(mesh, f);
    centre += w * (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    area += w;
  }
  std::size_t face = 0;
  grasp::SurfaceGrasp g;
  g.point = geometry::nearest_surface_point(mesh, centre / area, &face);
  g.normal = geometry::face_normal(mesh, face);
  g.roll = a.roll_deg * M_PI / 180, g.offset = a.offset;
  core::write_png(a.out, robot::gripper_figure(mesh, g, grasp::Gripper::builtin()));
  spdlog::info("wrote {}", a.out);
}

}  // namespace

namespace {

// One request line of `tograsp serve` as the options of `tograsp grasp` (the same names, with
// '_' for '-'). Throws InputError naming the key for an unknown key, a wrong type or range.
GraspArgs grasp_request(const nlohmann::json& r, const std::string& models) {
  if (!r.is_object()) throw InputError("request", "", "one JSON object per line");
  GraspArgs a;
  a.models = models;
  const std::map<std::string, std::string*> text = {
      {"cloud", &a.cloud},     {"depth", &a.depth},
      {"rgb", &a.rgb},         {"intrinsics", &a.intrinsics},
      {"task", &a.task},       {"category", &a.category},
      {"out", &a.out},         {"roi", &a.roi},
      {"tag_box", &a.tag_box}, {"tag_family", &a.tag_family},
      {"gripper", &a.gripper}, {"robot", &a.robot},
      {"urdf", &a.urdf}};
  auto number = [](const std::string& k, const nlohmann::json& v, double lo, double hi) {
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
      throw InputError("request", k, fmt::format("a number in [{}, {}]", lo, hi));
    return v.get<double>();
  };
  for (const auto& [k, v] : r.items()) {
    if (text.count(k)) {
      if (!v.is_string()) throw InputError("request", k, "a string");
      *text.at(k) = v.get<std::string>();
    } else if (k == "cluster" || k == "fallback" || k == "gated") {
      if (!v.is_boolean()) throw InputError("request", k, "true or false");
      (k == "cluster"    ? a.cluster
       : k == "fallback" ? a.candidates.fallback
                         : a.candidates.gate) = v.get<bool>();
    } else if (k == "tag_size") {
      a.tag_size = number(k, v, 1e-4, 10);
    } else if (k == "top") {
      a.candidates.top_k = static_cast<int>(number(k, v, 1, 1000));
    } else if (k == "points") {
      a.candidates.points = static_cast<int>(number(k, v, 1, 100000));
    } else if (k == "rolls") {
      a.candidates.rolls = static_cast<int>(number(k, v, 1, 64));
    } else if (k == "min_task") {
      a.candidates.min_task = number(k, v, 0, 1);
    } else if (k == "min_stability") {
      a.candidates.min_stability = number(k, v, 0, 1);
    } else if (k == "stability_weight") {
      a.candidates.stability_weight = number(k, v, 1, 1000);
    } else if (k != "id") {
      throw InputError("request", k, "a key of `tograsp grasp`'s options (docs/robot.md)");
    }
  }
  if (a.task.empty() || a.out.empty()) throw InputError("request", "task, out", "both given");
  return a;
}

// JSON lines in, one JSON line out per request, models loaded once.
void serve(const CLI::App& cmd, const Context& ctx, const std::string& models) {
  GraspSession session;
  std::size_t served = 0;
  for (std::string line; std::getline(std::cin, line);) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json reply = {{"ok", false}};
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const auto request = nlohmann::json::parse(line, nullptr, false);
      if (request.is_discarded()) throw InputError("request", "", "one JSON object per line");
      if (request.is_object() && request.contains("id")) reply["id"] = request["id"];
      const GraspArgs a = grasp_request(request, models);
      session.request = request;
      grasp_view(cmd, ctx, a, &session);
      const auto g = nlohmann::json::parse(core::read_file(fs::path(a.out) / "grasps.json"));
      reply["ok"] = true;
      for (const char* k : {"category", "table", "touches_border", "counts", "grasps", "seconds"})
        if (g.contains(k)) reply[k] = g[k];
      reply["out"] = a.out;
    } catch (const std::exception& e) {
      reply["error"] = e.what();
    }
    reply["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << reply.dump() << std::endl;
    ++served;
  }
  spdlog::info("serve: {} requests answered", served);
}

}  // namespace

void add_grasp_commands(CLI::App& app, Context& ctx) {
  static std::string serve_models;
  auto* sv = app.add_subcommand(
      "serve",
      "The robot side as a service: `grasp` requests as JSON lines on stdin, one JSON "
      "line answered on stdout each, models loaded once");
  add_models_option(sv, serve_models, "togt/ and togs/ (togs-<name>/ for another gripper)");
  sv->callback([&ctx, sv] { ctx.action = [&ctx, sv] { serve(*sv, ctx, serve_models); }; });

  static GraspArgs a;
  auto* g = app.add_subcommand(
      "grasp", "Task-oriented grasps from one RGB-D view: grasps.json and pictures");
  g->add_option("--cloud", a.cloud, "Organised or unorganised PCD / PLY cloud");
  g->add_option("--depth", a.depth, "Depth image (16-bit PNG in depth_scale units, or float m)");
  g->add_option("--rgb", a.rgb, "Colour image of the depth's size");
  g->add_option("--intrinsics", a.intrinsics,
                "YAML fx fy cx cy width height [depth_scale] (fitted for organised clouds)");
  g->add_option("--task", a.task, "Task")->required();
  g->add_option("--category", a.category, "Object category (default: the task's only one)");
  add_models_option(g, a.models, "togt/ and togs/ (togs-<name>/ for another --gripper)");
  add_gripper_option(g, a.gripper);
  g->add_option("--out", a.out, "Output directory")->required();
  g->add_option("--tag-family", a.tag_family, "AprilTag family");
  g->add_option("--tag-size", a.tag_size, "Tag black-square edge, m")->check(positive_number());
  g->add_option("--tag-box", a.tag_box, "Object box in the tag frame: x0,y0,z0,x1,y1,z1 (m)");
  g->add_option("--roi", a.roi, "No tag: object box in the camera frame x0,y0,z0,x1,y1,z1 (m)");
  g->add_flag("--cluster", a.cluster, "No tag: the largest cluster above the table");
  g->add_option("--robot", a.robot, "Robot YAML: base pose, workspace, approach cone, URDF");
  g->add_option("--urdf", a.urdf, "URDF for inverse kinematics (links from --robot)");
  g->add_option("--points", a.candidates.points, "Surface points sampled")
      ->check(CLI::Range(1, 100000));
  g->add_option("--rolls", a.candidates.rolls, "Rolls per point")->check(CLI::Range(1, 64));
  g->add_option("--offsets", a.candidates.offsets, "Offsets s per roll, m")->delimiter(',');
  g->add_option("--min-task", a.candidates.min_task, "TOG-T threshold")
      ->check(CLI::Range(0.0, 1.0));
  g->add_option("--min-stability", a.candidates.min_stability, "TOG-S threshold")
      ->check(CLI::Range(0.0, 1.0));
  g->add_option("--top", a.candidates.top_k, "Grasps kept")->check(CLI::Range(1, 1000));
  g->add_flag("--fallback", a.candidates.fallback,
              "No valid grasp: the best task-suitable one, TOG-S's threshold ignored");
  g->add_option("--stability-weight", a.candidates.stability_weight,
                "TOG-S's output made a probability before the product: its odds / W (default: the "
                "weight its training gave positives; 1: the output as it is)")
      ->check(CLI::Range(1.0, 1000.0));
  g->add_flag("--gated", a.candidates.gate,
              "Rank the valid grasps by TOG-S alone, TOG-T a gate (docs/results.md)");
  g->callback([&ctx, g] { ctx.action = [&ctx, g] { std::cout << grasp_view(*g, ctx, a); }; });

  static SimulateArgs s;
  auto* v = app.add_subcommand("view", "Simulated RGB-D views");
  v->require_subcommand(1);
  auto* sim = v->add_subcommand("simulate", "Render a table, an AprilTag and an object");
  sim->add_option("--object", s.object, "Mesh in its category's canonical frame");
  sim->add_option("--lib", s.lib, "Library (with --id)");
  sim->add_option("--id", s.id, "Object id in --lib");
  sim->add_option("--out", s.out, "Output directory")->required();
  sim->add_option("--tag-size", s.scene.tag_size, "Tag edge, m")->check(positive_number());
  sim->add_option("--yaw", s.scene.yaw_deg, "Object turned about the vertical, degrees");
  sim->add_option("--rest-height", s.scene.rest_height,
                  "The object lies on a rest this high, m (then grasp --tag-box with z0 above it)")
      ->check(CLI::Range(0.0, 0.5));
  sim->add_option("--elevation", s.scene.elevation_deg, "Camera elevation, degrees")
      ->check(CLI::Range(5.0, 90.0));
  sim->add_option("--azimuth", s.scene.azimuth_deg, "Camera azimuth, degrees");
  sim->add_option("--distance", s.scene.distance, "Camera distance, m")->check(positive_number());
  sim->add_option("--noise", s.scene.depth_noise, "Depth noise std, m")
      ->check(non_negative_number());
  sim->callback([&ctx] { ctx.action = [&ctx] { simulate(ctx, s); }; });
  static FigureArgs f;
  auto* fig = v->add_subcommand("gripper", "Picture of g = (n, roll, s) and its gripper pose");
  fig->add_option("--lib", f.lib, "Library")->required();
  fig->add_option("--id", f.id, "Object id")->required();
  fig->add_option("--part", f.part, "Part whose centre holds p");
  fig->add_option("--roll", f.roll_deg, "Roll omega, degrees");
  fig->add_option("--offset", f.offset, "Offset s, m");
  fig->add_option("--out", f.out, "Output .png")->required();
  fig->callback([&ctx] { ctx.action = [] { gripper_figure(f); }; });
}

}  // namespace tograsp::cli
