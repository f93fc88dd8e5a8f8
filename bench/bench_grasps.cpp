// Human grasps, 1 thread: accepted grasps per second per category (target >= 2/s), the
// acceptance rate and the epsilon distribution; hand IK fits per second and their errors with
// noise-free and 5 mm-noisy keypoints.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/objects/generators.hpp"

namespace {

using namespace tograsp;

void BM_PlanGrasps(benchmark::State& state) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto rules = grasp::Rules::builtin(reg);
  const auto& cat = reg.all()[static_cast<std::size_t>(state.range(0))];
  const auto h = grasp::builtin_hand_config();
  const hand::HandModel hand(h.hand_length);
  grasp::PlannerOptions opt;
  opt.per_object = 10;
  int accepted = 0, attempts = 0;
  double seconds = 0;
  std::vector<double> eps;
  for (auto _ : state) {
    for (int i = 0; i < 6; ++i) {
      core::Rng gen = core::Rng(100).derive(cat.name + std::to_string(i));
      const auto mesh = objects::generate_object(cat, gen).mesh;
      const auto t0 = std::chrono::steady_clock::now();
      const grasp::GraspPlanner planner(mesh, cat.name, cat, rules.get(cat, ""), hand,
                                        h.eigengrasps, opt);
      core::Rng rng(static_cast<std::uint64_t>(i));
      grasp::PlanStats stats;
      for (const auto& g : planner.plan(rng, &stats)) eps.push_back(g.epsilon);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      accepted += stats.accepted;
      attempts += stats.attempts;
    }
  }
  std::sort(eps.begin(), eps.end());
  state.counters["grasps_per_s"] = accepted / seconds;
  state.counters["acceptance"] = static_cast<double>(accepted) / attempts;
  state.counters["eps_p10"] = eps.empty() ? 0 : eps[eps.size() / 10];
  state.counters["eps_median"] = eps.empty() ? 0 : eps[eps.size() / 2];
  state.counters["eps_p90"] = eps.empty() ? 0 : eps[eps.size() * 9 / 10];
  state.SetLabel(cat.name + ", realistic rule, 6 objects x 10 grasps, SDF build included");
}
BENCHMARK(BM_PlanGrasps)->DenseRange(0, 2)->Iterations(1)->Unit(benchmark::kSecond);

void BM_HandIk(benchmark::State& state) {
  const hand::HandModel model;
  const double noise = state.range(0) * 0.001;
  core::Rng rng(7);
  double error = 0, angle_error = 0;
  int fits = 0;
  for (auto _ : state) {
    hand::Beta b;
    for (int i = 0; i < hand::kJoints; ++i)
      b[i] = rng.uniform(hand::joints()[i].lower, hand::joints()[i].upper);
    const auto pose =
        geometry::make_pose(geometry::rotation_from_euler(Eigen::Vector3d(
                                rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3))),
                            Eigen::Vector3d(0, 0, 0.5));
    const hand::Keypoints truth = hand::posed_keypoints(model, pose, b);
    hand::Keypoints target = truth;
    for (auto& p : target)
      p += Eigen::Vector3d(rng.normal(0, noise), rng.normal(0, noise), rng.normal(0, noise));
    const auto fit = hand::fit_keypoints(model, target);
    const auto fitted = hand::posed_keypoints(model, fit.T_frame_hand, fit.beta);
    double e = 0;
    for (int k = 0; k < hand::kKeypoints; ++k)
      e += (fitted[k] - truth[k]).norm() / hand::kKeypoints;
    error += e;
    angle_error += (fit.beta - b).cwiseAbs().mean();
    ++fits;
  }
  state.SetItemsProcessed(fits);
  state.counters["kp_err_to_truth_mm"] = 1000 * error / fits;
  state.counters["beta_mae_deg"] = angle_error / fits * 180 / M_PI;
  state.SetLabel(noise > 0 ? "5 mm keypoint noise" : "noise-free");
}
BENCHMARK(BM_HandIk)->Arg(0)->Arg(5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
