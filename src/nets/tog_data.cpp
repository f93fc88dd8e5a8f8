#include "tograsp/nets/tog_data.hpp"

#include <optional>
#include <set>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/mined.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/grasp/planner.hpp"

namespace tograsp::nets {

namespace fs = std::filesystem;
using core::InputError;
using nlohmann::json;

namespace {

// Adds a grid of an object (its mesh's, or one view's) to `d`; returns its index.
int add_grid(TogData& d, geometry::VoxelGrid grid, const objects::ObjectEntry& e) {
  d.grids.push_back(std::move(grid));
  d.objects.push_back(e.category + "/" + e.id);
  d.categories.push_back(e.category);
  return static_cast<int>(d.grids.size()) - 1;
}

// A stability label line (`stability label` or `views`) as a sample on grid `object`.
TogSample stability_sample(const TogData& d, int object, const json& r, const fs::path& f) {
  TogSample s;
  s.object = object;
  s.g = grasp_features(grasp::surface_grasp_from_json(r.at("grasp"), f.string()),
                       d.grids[static_cast<std::size_t>(object)].frame);
  // Labels with repeated trials (stability label --repeats) teach their share held.
  s.label = r.contains("held_share") ? r.at("held_share").get<float>()
                                     : (r.at("stable").get<bool>() ? 1.f : 0.f);
  if (!(s.label >= 0 && s.label <= 1))
    throw InputError(f.string(), "held_share", "a share in [0, 1]");
  return s;
}

}  // namespace

std::vector<std::string> all_tasks(const objects::CategoryRegistry& reg) {
  std::set<std::string> t;
  for (const auto& c : reg.all()) t.insert(c.tasks.begin(), c.tasks.end());
  return {t.begin(), t.end()};
}

TogData stability_data(const objects::Library& lib, const std::string& split,
                       const grasp::Gripper& gripper) {
  const fs::path dir = lib.dir() / gripper.folder("stability");
  gripper.check_labels(dir);
  TogData d;
  for (const auto& e : lib.entries("", split)) {
    const fs::path f = dir / e.category / (e.id + ".jsonl");
    if (!fs::exists(f)) continue;
    const int object = add_grid(d, lib.load_voxels(e), e);
    for (const auto& r : core::read_jsonl(f))
      d.samples.push_back(stability_sample(d, object, r, f));
  }
  if (d.samples.empty())
    throw InputError(dir.string(), "split '" + split + "'",
                     "stability labels (tograsp stability label)");
  return d;
}

TogData view_stability_data(const objects::Library& lib, const std::string& split,
                            const grasp::Gripper& gripper) {
  const fs::path dir = lib.dir() / views_folder(gripper);
  gripper.check_labels(dir);
  TogData d;
  for (const auto& e : lib.entries("", split)) {
    const fs::path f = dir / e.category / (e.id + ".jsonl");
    if (!fs::exists(f)) continue;
    std::map<int, int> grid_of;  // view -> index into d.grids
    for (const auto& r : core::read_jsonl(f)) {
      const int view = r.at("view").get<int>();
      auto it = grid_of.find(view);
      if (it == grid_of.end()) {
        const int object =
            add_grid(d,
                     geometry::load_binvox(dir / e.category / e.id /
                                           ("view" + std::to_string(view) + ".binvox")),
                     e);
        it = grid_of.emplace(view, object).first;
      }
      d.samples.push_back(stability_sample(d, it->second, r, f));
    }
  }
  if (d.samples.empty())
    throw InputError(dir.string(), "split '" + split + "'",
                     "view stability labels (tograsp stability views)");
  return d;
}

void append(TogData& d, const TogData& more) {
  const int shift = static_cast<int>(d.grids.size());
  d.grids.insert(d.grids.end(), more.grids.begin(), more.grids.end());
  d.objects.insert(d.objects.end(), more.objects.begin(), more.objects.end());
  d.categories.insert(d.categories.end(), more.categories.begin(), more.categories.end());
  for (auto s : more.samples) {
    s.object += shift;
    d.samples.push_back(s);
  }
}

TaskGrasps planned_task_grasps(const objects::Library& lib, const fs::path& dir,
                               const objects::CategoryRegistry& reg) {
  TaskGrasps out;
  const hand::HandModel hand(grasp::builtin_hand_config().hand_length);
  for (const auto& e : lib.entries()) {
    const auto& cat = reg.get(e.category, lib.dir().string());
    std::optional<geometry::Mesh> mesh;
    for (const auto& task : cat.tasks) {
      const fs::path f = dir / task / e.category / (e.id + ".jsonl");
      if (!fs::exists(f)) continue;
      const auto planned = grasp::read_grasps(f, cat);
      if (planned.empty()) continue;  // the planner found none for this object and task
      if (!mesh) mesh = lib.load(e).mesh;
      auto& list = out[e.category + "/" + e.id][task];
      for (const auto& h : planned)
        list.push_back(grasp::surface_grasp(hand, *mesh, h.T_object_hand));
    }
  }
  return out;
}

TaskGrasps mined_task_grasps(const objects::Library& lib, const fs::path& dir,
                             const objects::CategoryRegistry& reg) {
  TaskGrasps out;
  for (const auto& c : reg.all()) {
    for (const auto& task : c.tasks) {
      const fs::path f = dir / "grasps" / c.name / (task + ".jsonl");
      if (!fs::exists(f)) continue;
      for (const auto& r : dataset::read_mined_records(f)) {
        if (!r.mined) throw InputError(f.string(), "status", "mined records only");
        if (!lib.contains(c.name, r.mesh_id))
          throw InputError(f.string(), "mesh " + c.name + "/" + r.mesh_id, "a mesh of the library");
        out[c.name + "/" + r.mesh_id][task].push_back(*r.grasp);
      }
    }
  }
  return out;
}

void cap_task_grasps(TaskGrasps& grasps, int max_per_object, core::Rng& rng) {
  if (max_per_object < 0)
    throw InputError("--max-per-object", std::to_string(max_per_object), "0 (all) or more");
  if (max_per_object == 0) return;
  for (auto& [object, tasks] : grasps)
    for (auto& [task, list] : tasks) {
      if (list.size() <= static_cast<std::size_t>(max_per_object)) continue;
      rng.shuffle(list);
      list.resize(static_cast<std::size_t>(max_per_object));
    }
}

TogData task_data(const objects::Library& lib, const TaskGrasps& grasps, const std::string& split,
                  const objects::CategoryRegistry& reg, const std::vector<std::string>& tasks,
                  int random, core::Rng& rng) {
  TogData d;
  auto index_of = [&](const std::string& t) {
    return static_cast<int>(std::find(tasks.begin(), tasks.end(), t) - tasks.begin());
  };
  for (const auto& e : lib.entries("", split)) {
    const auto it = grasps.find(e.category + "/" + e.id);
    if (it == grasps.end()) continue;
    const auto& cat = reg.get(e.category, lib.dir().string());
    const int object = add_grid(d, lib.load_voxels(e), e);
    const auto& frame = d.grids.back().frame;
    const auto mesh = lib.load(e).mesh;
    for (const auto& task : cat.tasks) {
      const int t = index_of(task);
      const auto own = it->second.find(task);
      for (const auto& [other, list] : it->second) {
        for (const auto& g : list)
          d.samples.push_back({object, grasp_features(g, frame), t, other == task ? 1.f : 0.f});
      }
      // Random grasps away from every contact of this task, with the roll and offset of one of
      // the object's grasps: they differ from the positives in place only, so that the
      // network cannot tell them by a human palm's offset.
      std::vector<const grasp::SurfaceGrasp*> pool;
      for (const auto& [other, list] : it->second)
        for (const auto& g : list) pool.push_back(&g);
      const auto samples =
          geometry::sample_surface(mesh, static_cast<std::size_t>(4 * random), rng);
      int added = 0;
      for (std::size_t i = 0; i < samples.points.size() && added < random; ++i) {
        bool far = true;
        if (own != it->second.end())
          for (const auto& g : own->second)
            far = far && (g.point - samples.points[i]).norm() > 0.03;
        if (!far) continue;
        grasp::SurfaceGrasp g;
        g.point = samples.points[i];
        g.normal = samples.normals[i];
        const auto* like =
            pool[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(pool.size()) - 1))];
        g.roll = like->roll;
        g.offset = like->offset;
        d.samples.push_back({object, grasp_features(g, frame), t, 0.f});
        ++added;
      }
    }
  }
  if (d.samples.empty())
    throw InputError(lib.dir().string(), "split '" + split + "'", "objects with task grasps");
  return d;
}

std::vector<float> face_scores(const TogModel& model, const geometry::Mesh& mesh,
                               const geometry::VoxelGrid& grid, int task, int rolls,
                               const std::vector<double>& offsets) {
  if (rolls < 1 || offsets.empty())
    throw InputError("face scores", "rolls", "at least one roll and offset");
  const auto features = model.encode(grid);
  std::vector<GraspFeatures> g;
  const std::size_t per_face = static_cast<std::size_t>(rolls) * offsets.size();
  g.reserve(mesh.faces.size() * per_face);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    grasp::SurfaceGrasp s;
    s.point = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    s.normal = geometry::face_normal(mesh, f);
    for (int r = 0; r < rolls; ++r) {
      s.roll = -M_PI + 2 * M_PI * r / rolls;
      for (const double o : offsets) {
        s.offset = o;
        g.push_back(grasp_features(s, grid.frame));
      }
    }
  }
  const auto p = model.score(features, g, task);
  std::vector<float> out(mesh.faces.size());
  for (std::size_t f = 0; f < out.size(); ++f)
    out[f] = *std::max_element(p.begin() + f * per_face, p.begin() + (f + 1) * per_face);
  return out;
}

}  // namespace tograsp::nets
