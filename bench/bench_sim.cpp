// Stability labels, 1 thread: MuJoCo lift trials plus analytic tests per second per category
// (random candidates on one procedural object, as `tograsp stability label` draws them), with
// the share held.
#include <benchmark/benchmark.h>

#include "tograsp/core/rng.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/sim/stability.hpp"

namespace {

using namespace tograsp;

void BM_StabilityLabels(benchmark::State& state) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& cat = reg.all()[static_cast<std::size_t>(state.range(0))];
  core::Rng shape(3);
  const auto mesh = objects::generate_object(cat, shape).mesh;
  const auto gripper = grasp::Gripper::builtin();
  core::Rng rng(5);
  int labels = 0, held = 0;
  for (auto _ : state) {
    for (const auto& l : sim::label_candidates(mesh, gripper, 20, rng))
      ++labels, held += l.lift.stable;
  }
  state.SetLabel(cat.name);
  state.counters["labels/s"] = benchmark::Counter(labels, benchmark::Counter::kIsRate);
  state.counters["held"] = static_cast<double>(held) / labels;
}
BENCHMARK(BM_StabilityLabels)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(2);

}  // namespace

BENCHMARK_MAIN();
