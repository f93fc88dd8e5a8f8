// TOG-S labels on the views the robot side sees (`tograsp stability views`).
#include <fmt/format.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::eval {

using core::InputError;
using Eigen::Vector3d;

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

}  // namespace tograsp::eval
