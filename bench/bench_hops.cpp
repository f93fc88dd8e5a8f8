// HOPS inference at batch 1 on 2 threads: hand, object with the hand, refined hand, and
// retrieval over 300 precomputed library embeddings (target <= 10 ms); training samples per
// second at batch 32.
#include <benchmark/benchmark.h>

#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/runtime.hpp"

namespace {

using namespace tograsp::nets;

void BM_HopsInference(benchmark::State& state) {
  set_threads(2);
  torch::manual_seed(0);
  HopsNet net;
  net->eval();
  torch::NoGradGuard no_grad;
  const auto library = torch::nn::functional::normalize(
      torch::randn({300, 128}), torch::nn::functional::NormalizeFuncOptions().dim(1));
  HopsInput in{torch::randn({1, 3, 128, 128}),
               torch::randn({1, 3, 64, 64}),
               torch::randn({1, 3, 128, 128}),
               torch::randn({1, 3, 64, 64}),
               {},
               {},
               {},
               {}};
  for (auto _ : state) {
    const HopsOutput out = net->forward(in);
    benchmark::DoNotOptimize(net->match_logits(out.shape, library).argmax(1).item<int64_t>());
  }
  state.SetLabel("batch 1, 2 threads, retrieval over 300 meshes");
}
BENCHMARK(BM_HopsInference)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_HopsTrainStep(benchmark::State& state) {
  set_threads(2);
  torch::manual_seed(0);
  HopsNet net;
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  const int n = 32;
  HopsInput in{torch::randn({n, 3, 128, 128}),
               torch::randn({n, 3, 64, 64}),
               torch::randn({n, 3, 128, 128}),
               torch::randn({n, 3, 64, 64}),
               torch::randn({n, 3}),
               rotation_from_6d(torch::randn({n, 6})),
               {},
               {}};
  const auto voxels = torch::rand({n, 1, 50, 50, 50}).gt(0.7).to(torch::kFloat32);
  for (auto _ : state) {
    const HopsOutput out = net->forward(in);
    const auto loss = out.p_hand.pow(2).mean() + out.beta.pow(2).mean() +
                      out.p_object.pow(2).mean() + out.w_object.pow(2).mean() +
                      out.p_hand_refined.pow(2).mean() +
                      torch::binary_cross_entropy_with_logits(
                          net->match_logits(out.shape, net->encode_voxels(voxels)), torch::eye(n));
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel("samples; batch 32, 2 threads, forward + backward + Adam, shape loss included");
}
BENCHMARK(BM_HopsTrainStep)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
