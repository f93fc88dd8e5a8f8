#include "tograsp/eval/execution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/robot/tag.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::eval {

using core::InputError;
using Eigen::Vector3d;

namespace {

// Both closing rays, from each open finger towards the TCP, meet the mesh on parts the task
// allows. (The rules' approach terms are for the human palm and do not apply to the gripper.)
bool fingers_on_task(const geometry::Mesh& mesh, const geometry::Pose& T,
                     const grasp::PartRule& rule, const grasp::Gripper& gripper,
                     const Eigen::AlignedBox3d& box) {
  const Vector3d x = T.linear().col(0);
  for (const double side : {-1.0, 1.0}) {
    const Vector3d from = T.translation() + side * gripper.max_opening / 2 * x;
    std::size_t face = 0;
    const double t = geometry::first_hit(mesh, from, -side * x, &face);
    if (t < 0 || t > gripper.max_opening) return false;
    if (!rule.allows(mesh.face_parts[face], from - side * t * x, box.min(), box.max()))
      return false;
  }
  return true;
}

// Candidates whose closing region holds at least 3 visible points with a normal within the
// friction cone (mu = 0.5) of the closing axis: a GPD-like antipodal look on one view.
// vector<char>, not vector<bool>: the threads write neighbouring entries.
std::vector<char> antipodal_looking(const robot::ObjectGrid& obj,
                                    const std::vector<grasp::SurfaceGrasp>& grasps,
                                    const grasp::Gripper& gripper) {
  const double cos_cone = std::cos(std::atan(0.5));
  std::vector<char> ok(grasps.size(), 0);
  core::parallel_for(grasps.size(), [&](std::size_t i) {
    const geometry::Pose Ti = grasp::gripper_pose(grasps[i]).inverse();
    int n = 0;
    for (std::size_t k = 0; k < obj.points.size() && n < 3; ++k) {
      const Vector3d q = Ti * obj.points[k];
      if (std::abs(q.y()) > gripper.finger_width / 2 || std::abs(q.z()) > gripper.pad_depth / 2 ||
          std::abs(q.x()) > gripper.max_opening / 2)
        continue;
      n += std::abs((Ti.linear() * obj.normals[k]).x()) >= cos_cone;
    }
    ok[i] = n >= 3;
  });
  return ok;
}

}  // namespace

void label_parts(geometry::Mesh& mesh, const objects::Category& category,
                 const std::vector<PartBox>& boxes, const std::string& rest,
                 const std::string& where) {
  auto index = [&](const std::string& part) {
    const auto it = std::find(category.parts.begin(), category.parts.end(), part);
    if (it == category.parts.end())
      throw InputError(where, "part " + part, "a part of the " + category.name + " category");
    return static_cast<int>(it - category.parts.begin());
  };
  const int fallback = index(rest);
  std::vector<int> box_part;
  for (const auto& b : boxes) {
    if (b.axis < 0 || b.axis > 2 || !(b.from <= b.to))
      throw InputError(where, "part " + b.part, "an axis x, y or z and from <= to");
    box_part.push_back(index(b.part));
  }
  const auto bb = geometry::bounds(mesh);
  mesh.part_names = category.parts;
  mesh.face_parts.assign(mesh.faces.size(), fallback);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Vector3d c = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const int a = boxes[k].axis;
      const double frac = (c[a] - bb.min()[a]) / std::max(1e-12, bb.sizes()[a]);
      if (frac >= boxes[k].from - 1e-9 && frac <= boxes[k].to + 1e-9) {
        mesh.face_parts[f] = box_part[k];
        break;
      }
    }
  }
}

std::vector<Trial> run_execution(const std::vector<BenchObject>& objects,
                                 const objects::CategoryRegistry& categories,
                                 const grasp::Rules& rules, const std::filesystem::path& models,
                                 const ExecutionOptions& o) {
  const auto& gripper = o.gripper;
  std::map<std::string, robot::Scorer> scorers;
  std::vector<Trial> trials;
  std::size_t total = 0;
  for (const auto& ob : objects) total += categories.get(ob.category).tasks.size();
  core::Progress progress("bench tog", total * static_cast<std::size_t>(o.views));
  const core::Rng root(o.seed);
  for (const auto& ob : objects) {
    if (!ob.mesh.has_parts())
      throw InputError(ob.id, "parts", "part labels to judge the fingers' contacts by");
    const auto& cat = categories.get(ob.category);
    const sim::LiftTrial lift(ob.mesh, gripper);
    const auto box = geometry::bounds(ob.mesh);
    for (const auto& task : cat.tasks) {
      const auto& rule = rules.get(cat, task);
      auto& scorer = scorers[ob.category + "/" + task];
      if (!scorer) scorer = robot::tog_scorer(models, ob.category, task, gripper);
      for (int v = 0; v < o.views; ++v) {
        core::Rng rng = root.derive(fmt::format("{}/{}/{}", ob.id, task, v));
        robot::SceneOptions scene;
        scene.yaw_deg = rng.uniform(-o.max_yaw_deg, o.max_yaw_deg);
        scene.depth_noise = 0.001;
        const auto sim = robot::simulate_view(ob.mesh, scene, rng.next_u64());
        Trial base{ob.id, ob.category, ob.source, task, "", v, false, false, false, "", 0, 0};
        auto tags = robot::detect_tags(sim.view.rgb, sim.view.camera, scene.family, scene.tag_size);
        std::optional<robot::Segmentation> seg;
        if (!tags.empty()) {
          robot::refine_tag_pose(tags[0], sim.view);
          try {
            seg = robot::segment_object(sim.view, tags[0].T_camera_tag, std::nullopt, {}, ob.id);
          } catch (const InputError& e) {
            spdlog::debug("{}: {}", ob.id, e.what());
          }
        }
        if (!seg) {
          for (const auto& m : kMethods) {
            Trial t = base;
            t.method = m, t.outcome = tags.empty() ? "no tag" : "no object";
            trials.push_back(t);
          }
          progress.tick();
          continue;
        }
        // The networks score the candidates once; the methods differ in what they keep.
        std::vector<float> task_s, stab_s;
        const robot::Scorer cached = [&](const geometry::VoxelGrid& grid,
                                         const std::vector<grasp::SurfaceGrasp>& g,
                                         std::vector<float>& t, std::vector<float>& s) {
          if (task_s.size() != g.size()) scorer(grid, g, task_s, stab_s);
          t = task_s, s = stab_s;
        };
        const auto object = robot::object_grid(*seg);
        core::Rng pick = rng.derive("random");
        for (const auto& m : kMethods) {
          robot::Scorer method = cached;
          if (m == "stability") {
            method = [&](const geometry::VoxelGrid& grid, const std::vector<grasp::SurfaceGrasp>& g,
                         std::vector<float>& t, std::vector<float>& s) {
              cached(grid, g, t, s);
              t.assign(g.size(), 1.f);
            };
          } else if (m == "random") {
            method = [&](const geometry::VoxelGrid&, const std::vector<grasp::SurfaceGrasp>& g,
                         std::vector<float>& t, std::vector<float>& s) {
              const auto looks = antipodal_looking(object, g, gripper);
              t.assign(g.size(), 1.f);
              s.resize(g.size());
              for (std::size_t i = 0; i < g.size(); ++i)
                s[i] = looks[i] ? static_cast<float>(pick.uniform(0.5, 1.0)) : 0.f;
            };
          }
          const auto sel =
              robot::select_grasps(sim.view, *seg, method, gripper, {}, nullptr, o.candidates);
          Trial t = base;
          t.method = m;
          if (sel.top.empty()) {
            t.outcome = "no grasp";
          } else {
            const auto& g = sel.top[0];
            const geometry::Pose T = sim.T_camera_object.inverse() * g.T_camera_gripper;
            const auto r = lift.run(T);
            t.selected = true, t.held = r.stable, t.outcome = r.outcome;
            t.on_task = fingers_on_task(ob.mesh, T, rule, gripper, box);
            t.task_score = g.task, t.stability = g.stability;
          }
          trials.push_back(t);
        }
        progress.tick();
      }
    }
  }
  return trials;
}

std::pair<double, double> wilson(int k, int n) {
  if (n == 0) return {0, 1};
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double d = 1 + z * z / n, c = (p + z * z / (2 * n)) / d;
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

std::string execution_markdown(const std::vector<Trial>& trials) {
  struct Row {
    int n = 0, selected = 0, held = 0, on_task = 0, success = 0;
  };
  std::map<std::vector<std::string>, Row> rows;
  for (const auto& t : trials)
    for (const auto& key : {std::vector<std::string>{t.source, t.category, t.task, t.method},
                            std::vector<std::string>{t.source, "all", "all", t.method}}) {
      auto& r = rows[key];
      ++r.n, r.selected += t.selected, r.held += t.held, r.on_task += t.selected && t.on_task;
      r.success += t.held && t.on_task;
    }
  std::string md =
      "| objects | category | task | method | trials | grasp chosen | held | fingers on the task's "
      "parts | success | 95 % interval | success when chosen |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [k, r] : rows) {
    const auto [lo, hi] = wilson(r.success, r.n);
    md +=
        fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} % | {:.0f}–{:.0f} % | {} |\n",
                    k[0], k[1], k[2], k[3], r.n, r.selected, r.held, r.on_task,
                    100.0 * r.success / std::max(1, r.n), 100 * lo, 100 * hi,
                    r.selected ? fmt::format("{:.0f} %", 100.0 * r.success / r.selected) : "–");
  }
  return md;
}

}  // namespace tograsp::eval
