// TOG-T scoring on 2 threads: grasps scored per second with the grid encoded once (target
// >= 100 000/s), the same for a TOG-S with the local view (the grid sampled between the
// fingers of each grasp: `togs train --local-crop`), and the encoding of one 50^3 grid. The weights
// are a one-epoch model on one cube: speed does not depend on them. Training: grasps per second of
// one epoch over 64 objects x 32 grasps, with 32 grasps of an object sharing its grid encoding (the
// default) and with every grasp encoding its own grid (arg 1; the network's cost before; target >=
// 2 000/s), and with the local view (second arg 1).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "tograsp/core/rng.hpp"
#include "tograsp/nets/runtime.hpp"
#include "tograsp/nets/tog.hpp"

namespace {

using namespace tograsp;
namespace fs = std::filesystem;

struct Fixture {
  Fixture() {
    nets::set_threads(2);
    const auto frame = geometry::fit_frame(
        Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05)));
    grid = geometry::VoxelGrid(frame);
    for (int x = 10; x < 40; ++x)
      for (int y = 20; y < 30; ++y)
        for (int z = 15; z < 35; ++z) grid.occupancy[grid.index(x, y, z)] = 1;
    nets::TogData d;
    d.grids = {grid}, d.objects = {"knife/k"}, d.categories = {"knife"};
    core::Rng rng(1);
    for (int i = 0; i < 100000; ++i) {
      grasp::SurfaceGrasp g;
      g.point = Eigen::Vector3d(rng.uniform(-0.05, 0.05), rng.uniform(-0.01, 0.01), 0.02);
      g.roll = rng.uniform(-3, 3), g.offset = rng.uniform(-0.03, 0);
      grasps.push_back(nets::grasp_features(g, frame));
    }
    for (int i = 0; i < 4; ++i) d.samples.push_back({0, grasps[i], 0, float(i % 2)});
    dir = fs::temp_directory_path() / "tograsp-bench-tog";
    fs::remove_all(dir);
    nets::TogTrainOptions o;
    o.out = dir, o.epochs = 1;
    nets::train_tog(nets::TogKind::kTask, d, nullptr, {"cut", "handover"},
                    {{"knife", {"cut", "handover"}}}, o);
    model = std::make_unique<nets::TogModel>(dir);
    o.out = dir / "local", o.local_crop = grasp::Gripper::builtin();
    for (auto& s : d.samples) s.task = -1;
    nets::train_tog(nets::TogKind::kStability, d, nullptr, {}, {{"knife", {"cut"}}}, o);
    local = std::make_unique<nets::TogModel>(o.out);
  }
  ~Fixture() { fs::remove_all(dir); }
  geometry::VoxelGrid grid;
  std::vector<nets::GraspFeatures> grasps;
  fs::path dir;
  std::unique_ptr<nets::TogModel> model, local;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ScoreCached(benchmark::State& state) {
  auto& f = fixture();
  const auto features = f.model->encode(f.grid);
  for (auto _ : state) benchmark::DoNotOptimize(f.model->score(features, f.grasps, 0));
  state.counters["grasps/s"] = benchmark::Counter(
      static_cast<double>(f.grasps.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScoreCached)->Unit(benchmark::kMillisecond)->MinTime(2);

void BM_ScoreCachedLocalView(benchmark::State& state) {
  auto& f = fixture();
  const auto features = f.local->encode(f.grid);
  for (auto _ : state) benchmark::DoNotOptimize(f.local->score(features, f.grasps, -1));
  state.counters["grasps/s"] = benchmark::Counter(
      static_cast<double>(f.grasps.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScoreCachedLocalView)->Unit(benchmark::kMillisecond)->MinTime(2);

void BM_EncodeGrid(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.model->encode(f.grid));
}
BENCHMARK(BM_EncodeGrid)->Unit(benchmark::kMillisecond)->MinTime(1);

void BM_Train(benchmark::State& state) {
  auto& f = fixture();
  nets::TogData d;
  for (int o = 0; o < 64; ++o) {
    d.grids.push_back(f.grid);
    d.objects.push_back("knife/k" + std::to_string(o)), d.categories.push_back("knife");
    for (int i = 0; i < 32; ++i)
      d.samples.push_back({o, f.grasps[32 * o + i], -1, float(i % 4 == 0)});
  }
  nets::TogTrainOptions o;
  o.out = f.dir / "train";
  o.epochs = 1;
  o.grasps_per_object = static_cast<int>(state.range(0));
  o.batch_size = o.grasps_per_object == 1 ? 64 : 256;
  if (state.range(1)) o.local_crop = grasp::Gripper::builtin();
  double rate = 0;
  for (auto _ : state) {
    fs::remove_all(o.out);
    rate = nets::train_tog(nets::TogKind::kStability, d, nullptr, {}, {{"knife", {"cut"}}}, o)
               .samples_per_second;
  }
  state.counters["grasps/s"] = rate;
}
BENCHMARK(BM_Train)
    ->Args({32, 0})
    ->Args({1, 0})
    ->Args({32, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
