// HOPS inference at batch 1 on 2 threads: hand, object with the hand, refined hand, and
// retrieval (the expected-F1 choice) over 300 precomputed library embeddings (target <= 10 ms);
// the pairwise F1 of a 300-mesh category, computed when a predictor loads; training samples per
// second at batch 32.
#include <benchmark/benchmark.h>

#include <random>

#include "tograsp/geometry/voxel.hpp"
#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/hops_predict.hpp"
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
               {},
               torch::randn({1, 6})};
  const std::vector<double> f1(300 * 300, 0.5);  // its values do not change the cost
  for (auto _ : state) {
    const HopsOutput out = net->forward(in);
    const torch::Tensor l = net->match_logits(out.shape, library)[0].to(torch::kFloat64);
    const std::vector<double> logits(l.data_ptr<double>(), l.data_ptr<double>() + l.numel());
    benchmark::DoNotOptimize(expected_f1_choice(logits, f1, kRetrievalTemperature));
  }
  state.SetLabel("batch 1, 2 threads, retrieval over 300 meshes");
}
BENCHMARK(BM_HopsInference)->Unit(benchmark::kMillisecond)->UseRealTime();

// The retrieval library's pairwise F1 for one category of 300 meshes of 50^3 voxels, a third
// occupied at random (HopsPredictor pays it once per category when it loads).
void BM_RetrievalPairwiseF1(benchmark::State& state) {
  std::mt19937 rng(1);
  std::vector<tograsp::geometry::VoxelGrid> grids(300);
  for (auto& g : grids) {
    g.occupancy.resize(50 * 50 * 50);
    for (auto& v : g.occupancy) v = rng() % 3 == 0;
  }
  for (auto _ : state) benchmark::DoNotOptimize(tograsp::geometry::pairwise_f1(grids));
  state.SetLabel("300 grids of 50^3, 44 850 pairs");
}
BENCHMARK(BM_RetrievalPairwiseF1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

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
               {},
               torch::randn({n, 6})};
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
