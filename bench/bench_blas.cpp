// LibTorch's BLAS: 2048^2 sgemm GFLOP/s. About 4-5 with Debian's reference BLAS, about 90 with
// OpenBLAS (libopenblas0-openmp) on these machines.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "tograsp/nets/runtime.hpp"

namespace {

void BM_Sgemm(benchmark::State& state) {
  tograsp::nets::set_threads(static_cast<int>(state.range(1)));
  const int64_t n = state.range(0);
  const auto a = torch::rand({n, n}), b = torch::rand({n, n});
  for (auto _ : state) benchmark::DoNotOptimize(torch::mm(a, b).data_ptr<float>());
  state.counters["GFLOP/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 2.0 * n * n * n / 1e9, benchmark::Counter::kIsRate);
  state.SetLabel(tograsp::nets::blas_library());
}
BENCHMARK(BM_Sgemm)->Args({2048, 1})->Args({2048, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
