// MediaPipe Hands through our TFLite loader on a real photo: palm detection alone, landmarks
// alone, and both, in wall milliseconds per image (target: <= 60 ms on 2 cores). Needs the models
// of scripts/install-deps.sh and ../shared/data/photos-ho3d.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "tograsp/hands/detect.hpp"
#include "tograsp/nets/runtime.hpp"

namespace {

using namespace tograsp;

const std::filesystem::path kModels = std::filesystem::path(TOGRASP_MODELS_DIR) / "mediapipe";
const std::string kPhoto = std::string(TOGRASP_SHARED_DATA) + "/photos-ho3d/train_SS1_0366.png";

void run(benchmark::State& state, int stage) {
  if (!std::filesystem::exists(kModels / "VERSION") || !std::filesystem::exists(kPhoto)) {
    state.SkipWithError("models (scripts/install-deps.sh) or photos-ho3d absent");
    return;
  }
  nets::set_threads(2);
  hands::DetectorOptions o;
  o.full = state.range(0) == 1;
  const hands::Detector d(kModels, o);
  const cv::Mat bgr = cv::imread(kPhoto);
  const auto palms = d.palms(bgr);
  if (palms.empty()) {
    state.SkipWithError("no palm in the photo");
    return;
  }
  const hands::Rect crop = hands::hand_rect(palms[0], bgr.cols, bgr.rows);
  for (auto _ : state) {
    if (stage == 0) benchmark::DoNotOptimize(d.palms(bgr));
    if (stage == 1) benchmark::DoNotOptimize(d.landmarks(bgr, crop));
    if (stage == 2) benchmark::DoNotOptimize(d.detect(bgr));
  }
  state.SetLabel(o.full ? "full" : "lite");
}

void BM_PalmDetection(benchmark::State& s) {
  run(s, 0);
}
void BM_Landmarks(benchmark::State& s) {
  run(s, 1);
}
void BM_PalmAndLandmarks(benchmark::State& s) {
  run(s, 2);
}
BENCHMARK(BM_PalmDetection)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Landmarks)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PalmAndLandmarks)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
