#include "tograsp/eval/execution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <functional>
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

// A grasp's robust outcome on one set of draws: held, and held with both fingers on the
// task's parts.
struct Robust {
  int held = 0, success = 0;
};

// The robust oracle of one view, into `o`: the best of `known` (the methods' choices, scored on
// the view's draws) and then of `shortlist` (robust_pick), executed again on the fresh draws.
void robust_oracle(Trial& o, const std::vector<std::pair<geometry::Pose, Robust>>& known,
                   const std::vector<geometry::Pose>& shortlist,
                   const std::function<Robust(const geometry::Pose&)>& execute_fresh,
                   const std::function<bool(const geometry::Pose&, int)>& succeeds, int draws) {
  int best = -1;
  geometry::Pose T = geometry::Pose::Identity();
  for (const auto& [pose, r] : known)
    if (r.success > best) best = r.success, T = pose;
  const RobustPick pick = robust_pick(best, shortlist.size(), draws, [&](std::size_t i, int d) {
    return succeeds(shortlist[i], d);
  });
  o.robust_executed += pick.executed;
  if (pick.index >= 0) best = pick.successes, T = shortlist[static_cast<std::size_t>(pick.index)];
  o.robust_trials = draws;
  if (best < 0) return;  // no candidate succeeded in any draw
  const Robust again = execute_fresh(T);
  o.robust_executed += draws;
  o.robust_selection = best, o.robust_held = again.held, o.robust_success = again.success;
  o.T_robust = T;
}

}  // namespace

RobustPick robust_pick(int floor, std::size_t candidates, int draws,
                       const std::function<bool(std::size_t, int)>& succeeds) {
  RobustPick pick;
  int best = floor;
  const std::size_t batch = static_cast<std::size_t>(core::default_threads());
  for (std::size_t from = 0; from < candidates && best < draws; from += batch) {
    const std::size_t n = std::min(batch, candidates - from);
    const int limit = draws - std::max(best, 0);  // failures that rule a candidate out
    std::vector<int> got(n, -1), ran(n, 0);
    core::parallel_for(n, [&](std::size_t k) {
      int success = 0, failed = 0;
      for (int d = 0; d < draws && failed < limit; ++d, ++ran[k])
        ++(succeeds(from + k, d) ? success : failed);
      if (failed < limit) got[k] = success;
    });
    for (std::size_t k = 0; k < n; ++k) {
      pick.executed += ran[k];
      if (got[k] > best)
        best = got[k], pick.index = static_cast<int>(from + k), pick.successes = best;
    }
  }
  return pick;
}

std::vector<Trial> run_execution(const std::vector<BenchObject>& objects,
                                 const objects::CategoryRegistry& categories,
                                 const grasp::Rules& rules, const std::filesystem::path& models,
                                 const ExecutionOptions& o) {
  if (o.trials < 1) throw InputError("bench tog", "trials", "at least 1 execution per grasp");
  if (o.oracle_shortlist < 0) throw InputError("bench tog", "oracle shortlist", "at least 0");
  const auto& gripper = o.gripper;
  // The TOG-T folders the methods read, each once: the release one always (loading it throws
  // when it is missing), another only where it exists, and a method only with its folder.
  std::vector<std::string> togts;
  for (const auto& m : kMethods)
    if (!m.togt.empty() && std::find(togts.begin(), togts.end(), m.togt) == togts.end() &&
        (m.togt == "togt" || std::filesystem::exists(models / m.togt)))
      togts.push_back(m.togt);
  const auto runs = [&](const Method& m) {
    return m.ranking == Ranking::kOracle
               ? o.oracle_sample > 0
               : std::find(togts.begin(), togts.end(), m.togt) != togts.end();
  };
  robot::ScorerCache scorers;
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
      // This category and task's scorer per TOG-T, loaded once per run.
      std::map<std::string, robot::CategoryScorer> scorer_of;
      for (const auto& togt : togts)
        scorer_of[togt] = scorers.scorer(models, ob.category, task, gripper, togt);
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
            t.method = m.name, t.outcome = view.failure, t.robust_trials = o.trials;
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
                if (task_s.size() != g.size()) scorer_of.at(togt).scorer(grid, g, task_s, stab_s);
                t = task_s, s = stab_s;
              };
        };
        const auto object = robot::object_grid(*seg);
        core::Rng pick = rng.derive("random");
        // The view's draws of the error model: one set the methods share, one fresh set for
        // the robust oracle's report.
        core::Rng error_rng = rng.derive("errors"), fresh_rng = rng.derive("errors/fresh");
        const auto draws = sim::draw_perturbations(o.errors, o.trials, error_rng);
        const auto fresh = sim::draw_perturbations(o.errors, o.trials, fresh_rng);
        const auto execute = [&](const geometry::Pose& T, const std::vector<sim::Perturbation>& P) {
          const auto held = sim::robust_lift(lift, T, P);
          Robust r;
          for (std::size_t k = 0; k < P.size(); ++k)
            if (held[k]) {
              ++r.held;
              r.success += fingers_on_task(ob.mesh, sim::perturbed(T, P[k]), rule, gripper, box);
            }
          return r;
        };
        // The methods' choices on `draws`, each distinct grasp executed once.
        std::vector<std::pair<geometry::Pose, Robust>> known;
        const auto robust_of = [&](const geometry::Pose& T) {
          for (const auto& [pose, r] : known)
            if (pose.matrix() == T.matrix()) return r;
          known.emplace_back(T, execute(T, draws));
          return known.back().second;
        };
        std::vector<Trial> chosen;
        for (const auto& m : kMethods) {
          if (m.ranking == Ranking::kOracle || !runs(m)) continue;
          const std::string& togt = m.togt;
          robot::Scorer method = cached(togt);
          auto candidates = o.candidates;
          candidates.fallback = m.fallback;
          candidates.gate = m.gate;
          if (m.ranking == Ranking::kStability) {
            method = [&, ours = method](const geometry::VoxelGrid& grid,
                                        const std::vector<grasp::SurfaceGrasp>& g,
                                        std::vector<float>& t, std::vector<float>& s) {
              ours(grid, g, t, s);
              t.assign(g.size(), 1.f);
            };
          } else if (m.ranking == Ranking::kRandom) {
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
          const robot::CategoryScorer weighted(method, scorer_of.at(togt).stability_weight);
          const auto sel =
              robot::select_grasps(sim.view, *seg, weighted, gripper, {}, nullptr, candidates);
          Trial t = base;
          t.method = m.name;
          if (sel.top.empty()) {
            t.outcome = "no grasp";
          } else {
            const auto& g = sel.top[0];
            t.T_object_gripper = sim.T_camera_object.inverse() * g.T_camera_gripper;
            const auto r = lift.run(t.T_object_gripper);
            t.selected = true, t.held = r.stable, t.outcome = r.outcome, t.executed = 1;
            t.on_task = fingers_on_task(ob.mesh, t.T_object_gripper, rule, gripper, box);
            t.task_score = g.task, t.stability = g.stability;
            const std::size_t before = known.size();
            const Robust robust = robust_of(t.T_object_gripper);
            t.robust_held = robust.held, t.robust_success = robust.success;
            t.robust_executed = known.size() > before ? o.trials : 0;
          }
          t.robust_trials = o.trials;
          chosen.push_back(t);
        }
        trials.insert(trials.end(), chosen.begin(), chosen.end());
        if (!o.study && o.oracle_sample == 0) {
          progress.tick();
          continue;
        }
        // One feasible sample per view serves both oracles and the study.
        bool any = false;
        const auto sample =
            feasible_sample(sim, *seg, o, o.oracle_sample, rng.derive("oracle"), any);
        std::vector<char> on_task(sample.size());
        core::parallel_for(sample.size(), [&](std::size_t i) {
          on_task[i] = fingers_on_task(ob.mesh, sample[i].T_object_gripper, rule, gripper, box);
        });
        if (o.oracle_sample > 0) {
          Trial oracle = oracle_trial(base, chosen, sample, on_task, any, lift);
          // The robust oracle's shortlist: the on-task candidates the analytic robust test
          // rates highest on the methods' draws (ties in the sample's order).
          std::vector<std::size_t> idx;
          for (std::size_t i = 0; i < sample.size(); ++i)
            if (on_task[i]) idx.push_back(i);
          std::vector<double> rated(sample.size(), 0);
          core::parallel_for(idx.size(), [&](std::size_t k) {
            rated[idx[k]] =
                sim::robust_antipodal(ob.mesh, sample[idx[k]].T_object_gripper, gripper, draws);
          });
          std::stable_sort(idx.begin(), idx.end(),
                           [&](std::size_t a, std::size_t b) { return rated[a] > rated[b]; });
          std::vector<geometry::Pose> shortlist;
          for (std::size_t k = 0; k < idx.size() && static_cast<int>(k) < o.oracle_shortlist; ++k)
            shortlist.push_back(sample[idx[k]].T_object_gripper);
          robust_oracle(
              oracle, known, shortlist, [&](const geometry::Pose& T) { return execute(T, fresh); },
              [&](const geometry::Pose& T, int d) {
                const auto& p = draws[static_cast<std::size_t>(d)];
                const geometry::Pose at = sim::perturbed(T, p);
                return lift.run(at, p.friction).stable &&
                       fingers_on_task(ob.mesh, at, rule, gripper, box);
              },
              o.trials);
          trials.push_back(oracle);
        }
        if (o.study) {
          // Each candidate of the sample scored, and lifted when on the task's parts.
          std::vector<grasp::SurfaceGrasp> g;
          for (const auto& r : sample) g.push_back(r.g);
          std::map<std::string, std::vector<float>> task_of;
          std::vector<float> stability;
          for (const auto& togt : togts)
            scorer_of.at(togt).scorer(object.grid, g, task_of[togt], stability);
          const auto& ours = task_of.at("togt");
          const auto* truth = task_of.count("togt-truth") ? &task_of.at("togt-truth") : nullptr;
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

}  // namespace tograsp::eval
