// TOG-S labels on the views the robot side sees (`tograsp stability views`).
#include <fmt/format.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/sim/execution.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::eval {

using core::InputError;
using Eigen::Vector3d;

std::vector<LabelledView> label_views(const BenchObject& ob, const ExecutionOptions& o,
                                      int per_view, int robust) {
  if (per_view < 0) throw InputError(ob.id, "candidates per view", "at least 0");
  if (robust < 0) throw InputError(ob.id, "robust trials", "at least 0");
  const sim::LiftTrial lift(ob.mesh, o.gripper);
  const core::Rng root(o.seed);
  std::vector<LabelledView> out;
  for (int v = 0; v < o.views; ++v) {
    core::Rng rng = root.derive(fmt::format("views/{}/{}", ob.id, v));
    const BenchView b = bench_view(ob, o, rng);
    if (!b.seg) continue;
    bool any = false;
    const auto sample = per_view > 0
                            ? feasible_sample(b.sim, *b.seg, o, per_view, rng.derive("sample"), any)
                            : std::vector<robot::RankedGrasp>{};
    auto object = robot::object_grid(*b.seg);
    LabelledView lv{v, std::move(object.grid), std::move(object.points), std::move(object.normals),
                    std::vector<ViewLabel>(sample.size())};
    // The candidates' own draws, made before the parallel loop: the labels do not depend on
    // the thread count.
    std::vector<std::vector<sim::Perturbation>> draws(sample.size());
    for (std::size_t i = 0; i < sample.size(); ++i) {
      core::Rng e = rng.derive("errors/" + std::to_string(i));
      draws[i] = sim::draw_perturbations(o.errors, robust, e);
    }
    core::parallel_for(sample.size(), [&](std::size_t i) {
      const auto& T = sample[i].T_object_gripper;
      const auto r = lift.run(T);
      auto& l = lv.labels[i];
      l.g = sample[i].g, l.stable = r.stable, l.outcome = r.outcome;
      l.antipodal = sim::antipodal(ob.mesh, T, o.gripper).stable;
      const auto contacts = finger_contacts(ob.mesh, T, o.gripper);
      l.parts = {contacts[0].part, contacts[1].part};
      l.trials = robust;
      for (const auto& p : draws[i]) l.held += lift.run(sim::perturbed(T, p), p.friction).stable;
      l.analytic = sim::robust_antipodal(ob.mesh, T, o.gripper, draws[i]);
    });
    out.push_back(std::move(lv));
  }
  return out;
}

}  // namespace tograsp::eval
