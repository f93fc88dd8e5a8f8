#include "tograsp/eval/execution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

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

// The nearest hit of rays along the finger, a quarter pad apart (a thin handle passes between
// some of them). The rules' approach terms are for the human palm and do not apply to the gripper.
bool fingers_on_task(const geometry::Mesh& mesh, const geometry::Pose& T,
                     const grasp::PartRule& rule, const grasp::Gripper& gripper,
                     const Eigen::AlignedBox3d& box) {
  const Vector3d x = T.linear().col(0), y = T.linear().col(1), z = T.linear().col(2);
  // From the fingertip to the palm (the finger's box): the lift trial's fingers hold with their
  // whole inner face, so a thin part the pads pass under is met by the finger above them.
  const auto finger = gripper.boxes(gripper.max_opening)[1];
  const double tip = finger.centre.z() + finger.half.z(), length = 2 * finger.half.z();
  const int rays = static_cast<int>(std::ceil(4 * length / gripper.pad_depth - 1e-9));
  // Every ray lies in the plane through the TCP spanned by x and z: only the faces it cuts can
  // stop one.
  const double at_tcp = y.dot(T.translation());
  std::vector<std::size_t> cut;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    double lo = 1e300, hi = -1e300;
    for (const int v : mesh.faces[f]) {
      const double d = y.dot(mesh.vertices[v]) - at_tcp;
      lo = std::min(lo, d), hi = std::max(hi, d);
    }
    if (lo <= 1e-9 && hi >= -1e-9) cut.push_back(f);
  }
  for (const double side : {-1.0, 1.0}) {
    double nearest = gripper.max_opening;
    std::size_t contact = mesh.faces.size();
    Vector3d at;
    for (int k = 0; k <= rays; ++k) {
      const Vector3d from =
          T.translation() + side * gripper.max_opening / 2 * x + (tip - length * k / rays) * z;
      std::size_t face = 0;
      const double t = geometry::first_hit(mesh, cut, from, -side * x, &face);
      if (t >= 0 && t <= nearest) nearest = t, contact = face, at = from - side * t * x;
    }
    if (contact == mesh.faces.size() ||
        !rule.allows(mesh.face_parts[contact], at, box.min(), box.max()))
      return false;
  }
  return true;
}

BenchObject flatten_handle(const BenchObject& object, double thickness) {
  const auto& m = object.mesh;
  const auto it = std::find(m.part_names.begin(), m.part_names.end(), "handle");
  std::vector<Vector3d> handle;
  for (std::size_t f = 0; f < m.faces.size() && it != m.part_names.end(); ++f)
    if (m.face_parts[f] == it - m.part_names.begin())
      for (const int v : m.faces[f]) handle.push_back(m.vertices[v]);
  if (handle.empty()) throw InputError(object.id, "parts", "a handle to make thinner");
  Eigen::AlignedBox3d box;
  for (const auto& p : handle) box.extend(p);
  Eigen::AlignedBox1d middle;
  for (const auto& p : handle)
    if (std::abs(p.x() - box.center().x()) <= 0.05 * box.sizes().x())
      middle.extend(p.segment<1>(2));
  const double now = middle.isEmpty() ? box.sizes().z() : middle.sizes()(0);
  BenchObject flat = object;
  for (auto& v : flat.mesh.vertices) v.z() *= thickness / now;
  const double mm = 1000 * thickness;
  flat.id = fmt::format("{}_{:g}mm", object.id, mm);
  flat.source = fmt::format("flat, {:g} mm handle", mm);
  flat.flat = true;
  return flat;
}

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

BenchView bench_view(const BenchObject& ob, const ExecutionOptions& o, core::Rng& rng) {
  robot::SceneOptions scene;
  scene.yaw_deg = rng.uniform(-o.max_yaw_deg, o.max_yaw_deg);
  scene.depth_noise = 0.001;
  robot::SegmentOptions seg_options;
  if (!ob.flat && std::count(o.on_rest.begin(), o.on_rest.end(), ob.category) &&
      o.rest_height > 0) {
    scene.rest_height = o.rest_height;
    // The rest's top is hidden under the object; its sides end there, half a mm below.
    seg_options.tag_box.min.z() = o.rest_height + 5e-4;
  }
  BenchView b{robot::simulate_view(ob.mesh, scene, rng.next_u64()), std::nullopt, "no tag"};
  auto tags = robot::detect_tags(b.sim.view.rgb, b.sim.view.camera, scene.family, scene.tag_size);
  if (tags.empty()) return b;
  b.failure = "no object";
  robot::refine_tag_pose(tags[0], b.sim.view);
  try {
    b.seg =
        robot::segment_object(b.sim.view, tags[0].T_camera_tag, std::nullopt, seg_options, ob.id);
  } catch (const InputError& e) {
    spdlog::debug("{}: {}", ob.id, e.what());
  }
  return b;
}

std::vector<robot::RankedGrasp> feasible_sample(const robot::SimulatedView& sim,
                                                const robot::Segmentation& seg,
                                                const ExecutionOptions& opt, int count,
                                                core::Rng rng, bool& any) {
  auto every = opt.candidates;
  every.min_task = every.min_stability = 0, every.fallback = false;
  every.top_k = std::numeric_limits<int>::max();
  const robot::Scorer ones = [](const geometry::VoxelGrid&,
                                const std::vector<grasp::SurfaceGrasp>& g, std::vector<float>& t,
                                std::vector<float>& s) {
    t.assign(g.size(), 1.f), s.assign(g.size(), 1.f);
  };
  const auto feasible =
      robot::select_grasps(sim.view, seg, ones, opt.gripper, {}, nullptr, every).top;
  any = !feasible.empty();
  std::vector<std::size_t> order(feasible.size());
  std::iota(order.begin(), order.end(), 0);
  rng.shuffle(order);
  order.resize(std::min(order.size(), static_cast<std::size_t>(count)));
  std::vector<robot::RankedGrasp> sample;
  for (const std::size_t i : order) {
    sample.push_back(feasible[i]);
    sample.back().T_object_gripper = sim.T_camera_object.inverse() * feasible[i].T_camera_gripper;
  }
  return sample;
}

namespace {

// The oracle of one view: `chosen` (the methods' trials) first, then the feasible sample's
// candidates with both fingers on the task's parts (`on_task`), executed in batches until one
// holds; `any`: some candidate was feasible.
Trial oracle_trial(Trial o, const std::vector<Trial>& chosen,
                   const std::vector<robot::RankedGrasp>& sample, const std::vector<char>& on_task,
                   bool any, const sim::LiftTrial& lift) {
  o.method = "oracle";
  for (const auto& t : chosen)
    if (t.held && t.on_task) {
      o.selected = o.held = o.on_task = true;
      o.outcome = "held", o.T_object_gripper = t.T_object_gripper;
      return o;
    }
  std::vector<geometry::Pose> candidates;
  for (std::size_t i = 0; i < sample.size(); ++i)
    if (on_task[i]) candidates.push_back(sample[i].T_object_gripper);
  o.selected = any;
  o.outcome = any ? "none held" : "no feasible candidate";
  // Batches of a few per thread: the order of execution, hence the result, is fixed.
  const std::size_t batch = 4 * static_cast<std::size_t>(core::default_threads());
  for (std::size_t from = 0; from < candidates.size() && !o.held; from += batch) {
    const std::size_t n = std::min(batch, candidates.size() - from);
    std::vector<char> held(n, 0);
    core::parallel_for(n, [&](std::size_t k) { held[k] = lift.run(candidates[from + k]).stable; });
    o.executed += static_cast<int>(n);
    for (std::size_t k = 0; k < n && !o.held; ++k)
      if (held[k]) {
        o.held = o.on_task = true;
        o.outcome = "held", o.T_object_gripper = candidates[from + k];
      }
  }
  return o;
}

}  // namespace

std::vector<Trial> run_execution(const std::vector<BenchObject>& objects,
                                 const objects::CategoryRegistry& categories,
                                 const grasp::Rules& rules, const std::filesystem::path& models,
                                 const ExecutionOptions& o) {
  const auto& gripper = o.gripper;
  // TOG-T folders by method family; the truth rows only where their TOG-T exists.
  std::vector<std::string> togts = {"togt"};
  if (std::filesystem::exists(models / "togt-truth")) togts.push_back("togt-truth");
  const auto runs = [&](const std::string& m) {
    return (m.rfind("truth", 0) != 0 || togts.size() > 1) && (m != "oracle" || o.oracle_sample);
  };
  std::map<std::string, robot::CategoryScorer> scorers;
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
      // This category and task's scorer per TOG-T, loaded once per run (map nodes stay put).
      std::map<std::string, const robot::CategoryScorer*> scorer_of;
      for (const auto& togt : togts) {
        auto& scorer = scorers[togt + "/" + ob.category + "/" + task];
        if (!scorer.scorer) scorer = robot::tog_scorer(models, ob.category, task, gripper, togt);
        scorer_of[togt] = &scorer;
      }
      for (int v = 0; v < o.views; ++v) {
        core::Rng rng = root.derive(fmt::format("{}/{}/{}", ob.id, task, v));
        const BenchView view = bench_view(ob, o, rng);
        const auto& sim = view.sim;
        const auto& seg = view.seg;
        Trial base{ob.id, ob.category, ob.source, task, "", v, false, false, false, "", 0, 0};
        if (!seg) {
          for (const auto& m : kMethods) {
            if (!runs(m)) continue;
            Trial t = base;
            t.method = m, t.outcome = view.failure;
            trials.push_back(t);
          }
          progress.tick();
          continue;
        }
        // The networks score the candidates once per TOG-T; the methods differ in what they keep.
        std::map<std::string, std::pair<std::vector<float>, std::vector<float>>> scored;
        const auto cached = [&](const std::string& togt) -> robot::Scorer {
          return
              [&, togt](const geometry::VoxelGrid& grid, const std::vector<grasp::SurfaceGrasp>& g,
                        std::vector<float>& t, std::vector<float>& s) {
                auto& [task_s, stab_s] = scored[togt];
                if (task_s.size() != g.size()) scorer_of.at(togt)->scorer(grid, g, task_s, stab_s);
                t = task_s, s = stab_s;
              };
        };
        const auto object = robot::object_grid(*seg);
        core::Rng pick = rng.derive("random");
        std::vector<Trial> chosen;
        for (const auto& m : kMethods) {
          if (m == "oracle" || !runs(m)) continue;
          const std::string togt = m.rfind("truth", 0) == 0 ? "togt-truth" : "togt";
          robot::Scorer method = cached(togt);
          auto candidates = o.candidates;
          candidates.fallback = m.find("+fallback") != std::string::npos;
          candidates.gate = m == "ours-gated";
          if (m == "stability") {
            method = [&, ours = method](const geometry::VoxelGrid& grid,
                                        const std::vector<grasp::SurfaceGrasp>& g,
                                        std::vector<float>& t, std::vector<float>& s) {
              ours(grid, g, t, s);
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
          // Every method ranks with the TOG-S's weight (monotone where TOG-T is not used).
          const robot::CategoryScorer weighted(method, scorer_of.at(togt)->stability_weight);
          const auto sel =
              robot::select_grasps(sim.view, *seg, weighted, gripper, {}, nullptr, candidates);
          Trial t = base;
          t.method = m;
          if (sel.top.empty()) {
            t.outcome = "no grasp";
          } else {
            const auto& g = sel.top[0];
            t.T_object_gripper = sim.T_camera_object.inverse() * g.T_camera_gripper;
            const auto r = lift.run(t.T_object_gripper);
            t.selected = true, t.held = r.stable, t.outcome = r.outcome, t.executed = 1;
            t.on_task = fingers_on_task(ob.mesh, t.T_object_gripper, rule, gripper, box);
            t.task_score = g.task, t.stability = g.stability;
          }
          chosen.push_back(t);
        }
        trials.insert(trials.end(), chosen.begin(), chosen.end());
        // One feasible sample per view serves the oracle and the study; the oracle needs none
        // when a method succeeded.
        const bool solved = std::any_of(chosen.begin(), chosen.end(),
                                        [](const Trial& t) { return t.held && t.on_task; });
        if (!o.study && (o.oracle_sample == 0 || solved)) {
          if (o.oracle_sample > 0) trials.push_back(oracle_trial(base, chosen, {}, {}, true, lift));
          progress.tick();
          continue;
        }
        bool any = false;
        const auto sample =
            feasible_sample(sim, *seg, o, o.oracle_sample, rng.derive("oracle"), any);
        std::vector<char> on_task(sample.size());
        core::parallel_for(sample.size(), [&](std::size_t i) {
          on_task[i] = fingers_on_task(ob.mesh, sample[i].T_object_gripper, rule, gripper, box);
        });
        if (o.oracle_sample > 0)
          trials.push_back(oracle_trial(base, chosen, sample, on_task, any, lift));
        if (o.study) {
          // Each candidate of the sample scored, and lifted when on the task's parts.
          std::vector<grasp::SurfaceGrasp> g;
          for (const auto& r : sample) g.push_back(r.g);
          std::map<std::string, std::vector<float>> task_of;
          std::vector<float> stability;
          for (const auto& togt : togts)
            scorer_of.at(togt)->scorer(object.grid, g, task_of[togt], stability);
          const auto& ours = task_of.at("togt");
          const auto* truth = togts.size() > 1 ? &task_of.at("togt-truth") : nullptr;
          std::vector<StudyCandidate> rows(sample.size());
          core::parallel_for(sample.size(), [&](std::size_t i) {
            auto& r = rows[i];
            r.object = ob.id, r.source = ob.source, r.category = ob.category, r.task = task;
            r.view = v, r.task_score = ours[i], r.stability = stability[i];
            r.truth_score = truth ? (*truth)[i] : -1.f;
            r.on_task = on_task[i], r.T_object_gripper = sample[i].T_object_gripper;
            r.held = r.on_task && lift.run(sample[i].T_object_gripper).stable;
          });
          o.study->insert(o.study->end(), rows.begin(), rows.end());
          if (o.study_views) {
            StudyView sv{ob.id, task, v, {}, {}};
            const geometry::Pose T = sim.T_camera_object.inverse();
            for (std::size_t i = 0; i < seg->points.size(); ++i) {
              sv.points.push_back(T * seg->points[i]);
              sv.normals.push_back(T.linear() * seg->normals[i]);
            }
            o.study_views->push_back(std::move(sv));
          }
        }
        progress.tick();
      }
    }
  }
  return trials;
}

std::vector<LabelledView> label_views(const BenchObject& ob, const ExecutionOptions& o,
                                      int per_view) {
  if (per_view < 1) throw InputError(ob.id, "candidates per view", "at least 1");
  const sim::LiftTrial lift(ob.mesh, o.gripper);
  const core::Rng root(o.seed);
  std::vector<LabelledView> out;
  for (int v = 0; v < o.views; ++v) {
    core::Rng rng = root.derive(fmt::format("views/{}/{}", ob.id, v));
    const BenchView b = bench_view(ob, o, rng);
    if (!b.seg) continue;
    bool any = false;
    const auto sample = feasible_sample(b.sim, *b.seg, o, per_view, rng.derive("sample"), any);
    LabelledView lv{v, robot::object_grid(*b.seg).grid, std::vector<ViewLabel>(sample.size())};
    core::parallel_for(sample.size(), [&](std::size_t i) {
      const auto r = lift.run(sample[i].T_object_gripper);
      lv.labels[i] = {sample[i].g, r.stable, r.outcome};
    });
    out.push_back(std::move(lv));
  }
  return out;
}

std::pair<double, double> wilson(int k, int n) {
  if (n == 0) return {0, 1};
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double d = 1 + z * z / n, c = (p + z * z / (2 * n)) / d;
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

std::string execution_markdown(const std::vector<Trial>& trials) {
  using Key = std::vector<std::string>;
  // The oracle's verdict of each view, where it ran.
  std::map<Key, bool> oracle;
  for (const auto& t : trials)
    if (t.method == "oracle")
      oracle[{t.source, t.object, t.task, std::to_string(t.view)}] = t.held && t.on_task;
  struct Row {
    int n = 0, selected = 0, held = 0, on_task = 0, success = 0, no_good = 0, not_chosen = 0;
  };
  std::map<Key, Row> rows;  // source, category, task, method
  std::vector<std::string> methods;
  for (const auto& m : kMethods)
    for (const auto& t : trials)
      if (t.method == m) {
        methods.push_back(m);
        break;
      }
  if (methods.empty()) return "No trials.\n";
  for (const auto& t : trials)
    for (const auto& key :
         {Key{t.source, t.category, t.task, t.method}, Key{t.source, "all", "all", t.method}}) {
      auto& r = rows[key];
      const bool success = t.held && t.on_task;
      ++r.n, r.selected += t.selected, r.held += t.held, r.on_task += t.selected && t.on_task;
      r.success += success;
      const auto o = oracle.find({t.source, t.object, t.task, std::to_string(t.view)});
      if (!success && o != oracle.end()) ++(o->second ? r.not_chosen : r.no_good);
    }
  const auto pct = [](int k, int n) { return n ? fmt::format("{:.0f} %", 100.0 * k / n) : "–"; };
  const auto interval = [](int k, int n) {
    const auto [lo, hi] = wilson(k, n);
    return fmt::format("{:.0f}–{:.0f} %", 100 * lo, 100 * hi);
  };
  const auto headline = [&](const Key& k) {
    const auto o = rows.find({k[0], k[1], k[2], "oracle"});
    return o != rows.end() && o->second.success >= kFeasibleOracle * o->second.n;
  };

  std::string md = "Success (held through the shake, fingers on the task's parts) per task:\n\n";
  md += "| objects | category | task | trials | headline |";
  for (const auto& m : methods) md += " " + m + " |";
  md += "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) md += "---|";
  md += "\n";
  std::map<Key, Row> per_task;
  for (const auto& [k, r] : rows)
    if (k[3] == methods.front()) per_task[{k[0], k[1], k[2]}] = r;
  for (const auto& [k, r] : per_task) {
    if (k[1] == "all") continue;
    const bool head = headline(k);
    md += fmt::format("| {} | {} | {} | {} | {} |", k[0], k[1], k[2], r.n,
                      oracle.empty() ? "–"
                      : head         ? "yes"
                                     : "no");
    for (const auto& m : methods) {
      const auto& c = rows[{k[0], k[1], k[2], m}];
      md += " " + pct(c.success, c.n) + " |";
    }
    md += "\n";
  }

  if (!oracle.empty()) {
    md += fmt::format(
        "\nHeadline: the tasks where the oracle succeeds in at least {:.0f} % of the trials.\n\n"
        "| objects | tasks | method | trials | success | 95 % interval | of the oracle's |\n"
        "|---|---|---|---|---|---|---|\n",
        100 * kFeasibleOracle);
    std::map<Key, Row> sums;  // source, "headline" or "all", method
    for (const auto& [k, r] : rows) {
      if (k[1] == "all") continue;
      for (const auto& which : {std::string("all"), std::string("headline")}) {
        if (which == "headline" && !headline(k)) continue;
        auto& s = sums[{k[0], which, k[3]}];
        s.n += r.n, s.success += r.success;
      }
    }
    std::vector<std::string> sources;  // in the order of the trials
    for (const auto& t : trials)
      if (std::find(sources.begin(), sources.end(), t.source) == sources.end())
        sources.push_back(t.source);
    for (const auto& source : sources)
      for (const auto& which : {std::string("headline"), std::string("all")})
        for (const auto& m : methods) {
          const auto it = sums.find({source, which, m});
          if (it == sums.end()) continue;
          const auto& r = it->second;
          const int best = sums[{source, which, "oracle"}].success;
          md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", source, which, m, r.n,
                            pct(r.success, r.n), interval(r.success, r.n), pct(r.success, best));
        }
  }

  md +=
      "\nPer method; a failure is \"no good candidate\" when the oracle failed on the view too, "
      "else \"not chosen\":\n\n"
      "| objects | category | task | method | trials | grasp chosen | held | fingers on the task's "
      "parts | success | 95 % interval | success when chosen | failed: no good candidate | "
      "failed: not chosen |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [task, first] : per_task)
    for (const auto& m : methods) {
      const Key k = {task[0], task[1], task[2], m};
      if (m == "oracle" || !rows.count(k)) continue;
      const auto& r = rows.at(k);
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                        k[0], k[1], k[2], k[3], r.n, r.selected, r.held, r.on_task,
                        pct(r.success, r.n), interval(r.success, r.n), pct(r.success, r.selected),
                        oracle.empty() ? "–" : std::to_string(r.no_good),
                        oracle.empty() ? "–" : std::to_string(r.not_chosen));
    }
  return md;
}

}  // namespace tograsp::eval
