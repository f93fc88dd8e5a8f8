// Rendering a hand holding a knife at 128 x 128 (the HOPS input size): frames per second on 1
// and 2 threads, with the hand re-posed every frame (instances only, no BVH rebuild).
#include <benchmark/benchmark.h>

#include "tograsp/core/rng.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/render/hand_instances.hpp"

namespace {

using namespace tograsp;

void BM_RenderHandAndObject(benchmark::State& state) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& knife = reg.get("knife");
  core::Rng rng(3);
  const auto mesh = objects::generate_object(knife, rng).mesh;
  render::Scene scene;
  const int object = scene.add_mesh(
      mesh,
      {{{0.2f, 0.4f, 0.8f}, {0.9f, 0.5f, 0.1f}, {0.2f, 0.7f, 0.2f}, {0.8f, 0.2f, 0.2f}}, 0.2f, 1});
  scene.add_instance(
      object, geometry::make_pose(geometry::axis_rotation(0, 1.2), Eigen::Vector3d(0, 0, 0.4)), 1);
  const hand::HandModel model;
  const auto hand = render::add_hand(scene, model, {{{0.9f, 0.75f, 0.65f}}, 0, 0}, 2);
  render::Camera cam = render::Camera::with_fov(static_cast<int>(state.range(0)),
                                                static_cast<int>(state.range(0)), 50 * M_PI / 180);
  render::RenderOptions opt;
  opt.threads = static_cast<int>(state.range(1));
  std::size_t hand_pixels = 0;
  for (auto _ : state) {
    hand::Beta b = hand::Beta::Constant(rng.uniform(0.1, 0.8));
    render::pose_hand(scene, hand, model,
                      geometry::make_pose(geometry::rotation_from_euler(
                                              Eigen::Vector3d(M_PI, 0, rng.uniform(-1, 1))),
                                          Eigen::Vector3d(-0.05, 0.02, 0.36)),
                      hand::HandModel::clamp(b));
    scene.commit();
    const render::Frame f = scene.render(cam, opt);
    hand_pixels += static_cast<std::size_t>(cv::countNonZero(f.label == 2));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["hand_px"] = static_cast<double>(hand_pixels) / state.iterations();
  state.SetLabel("frames; knife + 21 hand capsules, RGB + depth + labels + parts");
}
BENCHMARK(BM_RenderHandAndObject)
    ->Args({128, 1})
    ->Args({128, 2})
    ->Args({64, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
