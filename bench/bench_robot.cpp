// The robot side on 640 x 480 views, 2 threads (target <= 0.3 s per view with ~10 000
// candidates): simulated views of a knife, a bottle and a spoon with a tag, and the real Kinect
// cloud of ../shared/data when present. Counters: seconds per stage. The TOG-T / TOG-S weights
// are one-epoch models: speed does not depend on them.
#include <benchmark/benchmark.h>

#include <spdlog/spdlog.h>
#include <filesystem>

#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/nets/runtime.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/simulate.hpp"
#include "tograsp/robot/tag.hpp"

namespace {

using namespace tograsp;
namespace fs = std::filesystem;

struct Models {
  Models() {
    nets::set_threads(2);
    core::set_default_threads(2);
    spdlog::set_level(spdlog::level::warn);
    dir = fs::temp_directory_path() / "tograsp-bench-robot";
    fs::remove_all(dir);
    geometry::VoxelGrid grid(geometry::fit_frame(
        Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05))));
    grid.occupancy[grid.index(25, 25, 25)] = 1;
    const auto reg = objects::CategoryRegistry::builtin();
    std::vector<std::pair<std::string, std::vector<std::string>>> category_tasks;
    for (const auto& n : reg.names()) category_tasks.emplace_back(n, reg.get(n).tasks);
    nets::TogData d;
    d.grids = {grid}, d.objects = {"knife/k"}, d.categories = {"knife"};
    for (int i = 0; i < 4; ++i) d.samples.push_back({0, {}, 0, float(i % 2)});
    nets::TogTrainOptions o;
    o.epochs = 1;
    o.out = dir / "togt";
    nets::train_tog(nets::TogKind::kTask, d, nullptr, {"cut", "handover", "pour", "stir"},
                    category_tasks, o);
    for (auto& s : d.samples) s.task = -1;
    o.out = dir / "togs";
    nets::train_tog(nets::TogKind::kStability, d, nullptr, {}, category_tasks, o);
  }
  ~Models() { fs::remove_all(dir); }
  fs::path dir;
};

Models& models() {
  static Models m;
  return m;
}

// Seconds per stage, summed over the iterations and reported as their means.
struct Split {
  std::map<std::string, double> sum;
  void add(const std::vector<std::pair<std::string, double>>& laps,
           const std::vector<std::pair<std::string, double>>& more) {
    for (const auto& list : {laps, more})
      for (const auto& [stage, s] : list) sum[stage] += s;
  }
  void report(benchmark::State& state) const {
    for (const auto& [stage, s] : sum)
      state.counters[stage] = s / static_cast<double>(state.iterations());
  }
};

void BM_SimulatedView(benchmark::State& state, const std::string& category,
                      const std::string& task) {
  const auto& m = models();
  const auto reg = objects::CategoryRegistry::builtin();
  core::Rng rng(11);
  const auto mesh = objects::generate_object(reg.get(category), rng).mesh;
  robot::SceneOptions so;
  so.depth_noise = 0.001;
  const auto sim = robot::simulate_view(mesh, so, 1);
  const auto scorer = robot::tog_scorer(m.dir, category, task);
  const auto gripper = grasp::Gripper::builtin();
  Split split;
  int candidates = 0;
  for (auto _ : state) {
    std::vector<std::pair<std::string, double>> laps;
    core::LapTimer timer(laps);
    auto tags = robot::detect_tags(sim.view.rgb, sim.view.camera, so.family, so.tag_size);
    robot::refine_tag_pose(tags.at(0), sim.view);
    timer.lap("tag");
    const auto seg =
        robot::segment_object(sim.view, tags[0].T_camera_tag, std::nullopt, {}, "bench");
    timer.lap("segment");
    const auto sel = robot::select_grasps(sim.view, seg, scorer, gripper, {}, nullptr, {});
    split.add(laps, sel.seconds);
    candidates = sel.counts.candidates;
  }
  split.report(state);
  state.counters["candidates"] = candidates;
}

void BM_RealCloud(benchmark::State& state) {
  const char* data = std::getenv("TOGRASP_DATA");
  const fs::path pcd =
      fs::path(data ? data : TOGRASP_SHARED_DATA) / "pcd" / "milk_cartoon_all_small_clorox.pcd";
  if (!fs::exists(pcd)) return state.SkipWithError("../shared/data/pcd not present");
  const auto& m = models();
  const auto scorer = robot::tog_scorer(m.dir, "bottle", "pour");
  const auto gripper = grasp::Gripper::builtin();
  const auto roi = robot::parse_box("0.1,-0.5,0.6,0.45,0.2,1.3", "roi");
  Split split;
  for (auto _ : state) {
    std::vector<std::pair<std::string, double>> laps;
    core::LapTimer timer(laps);
    const auto view = robot::load_cloud(pcd, nullptr);
    timer.lap("load");
    const auto seg = robot::segment_object(view, std::nullopt, roi, {}, "bench");
    timer.lap("segment");
    const auto sel = robot::select_grasps(view, seg, scorer, gripper, {}, nullptr, {});
    split.add(laps, sel.seconds);
  }
  split.report(state);
}

BENCHMARK_CAPTURE(BM_SimulatedView, knife_cut, "knife", "cut")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatedView, bottle_pour, "bottle", "pour")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulatedView, spoon_stir, "spoon", "stir")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RealCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
