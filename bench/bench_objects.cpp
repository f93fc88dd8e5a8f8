// Objects stage: voxelising the real YCB knife at 50^3 (target <= 5 ms solid, 1 thread) and
// procedural generation (target: 100 objects per category in <= 20 s in all).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/objects/generators.hpp"

namespace {

using namespace tograsp;

const geometry::Mesh* ycb_knife() {
  static const std::filesystem::path file =
      std::filesystem::path(TOGRASP_SHARED_DATA) / "ycb/knife/textured.obj";
  static const geometry::Mesh mesh =
      std::filesystem::exists(file) ? geometry::load_mesh(file, {1.0, true}) : geometry::Mesh{};
  return mesh.faces.empty() ? nullptr : &mesh;
}

void BM_VoxelizeYcbKnife(benchmark::State& state) {
  const geometry::Mesh* mesh = ycb_knife();
  if (!mesh) {
    state.SkipWithError("../shared/data/ycb/knife absent");
    return;
  }
  const bool solid = state.range(0) == 1;
  const auto frame = geometry::fit_frame(geometry::bounds(*mesh), 50, 1);
  std::size_t occupied = 0;
  for (auto _ : state) {
    const auto grid =
        solid ? geometry::voxelize_solid(*mesh, frame) : geometry::voxelize_surface(*mesh, frame);
    occupied = grid.count();
    benchmark::DoNotOptimize(occupied);
  }
  state.counters["faces"] = static_cast<double>(mesh->faces.size());
  state.counters["occupied"] = static_cast<double>(occupied);
  state.SetLabel(solid ? "solid" : "surface");
}
BENCHMARK(BM_VoxelizeYcbKnife)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Generate(benchmark::State& state) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& cat = reg.all()[static_cast<std::size_t>(state.range(0))];
  core::Rng root(1);
  int i = 0;
  for (auto _ : state) {
    core::Rng rng = root.derive(std::to_string(i++));
    benchmark::DoNotOptimize(objects::generate_object(cat, rng).mesh.faces.size());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(cat.name);
}
BENCHMARK(BM_Generate)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
