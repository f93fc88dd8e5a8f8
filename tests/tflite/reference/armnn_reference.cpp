// Reference outputs of a float32 TFLite model from Arm NN's CpuRef backend (an implementation
// independent of ours), for tests/data/mediapipe_reference.json. Input: "pattern" (the
// deterministic image of test_tflite.cpp) or a 224 x 224 PNG (RGB / 255). Prints one JSON
// object: output name -> values. Built and run by make_reference.sh, not by the project.
#include <armnn/ArmNN.hpp>
#include <armnnTfLiteParser/ITfLiteParser.hpp>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: armnn_reference MODEL.tflite pattern|IMAGE.png\n");
    return 2;
  }
  const std::string input = argv[2];
  std::vector<float> x(224 * 224 * 3);
  if (input == "pattern") {
    for (int y = 0; y < 224; ++y)
      for (int u = 0; u < 224; ++u)
        for (int c = 0; c < 3; ++c)
          x[(y * 224 + u) * 3 + c] = 0.5f + 0.4f * std::sin(0.11f * y + 0.07f * u + 1.3f * c);
  } else {
    cv::Mat bgr = cv::imread(input), rgb;
    if (bgr.rows != 224 || bgr.cols != 224) return 3;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    for (int i = 0; i < 224 * 224 * 3; ++i) x[i] = rgb.data[i] / 255.0f;
  }
  auto parser = armnnTfLiteParser::ITfLiteParser::Create();
  armnn::INetworkPtr net = parser->CreateNetworkFromBinaryFile(argv[1]);
  armnn::IRuntime::CreationOptions options;
  armnn::IRuntimePtr runtime = armnn::IRuntime::Create(options);
  armnn::IOptimizedNetworkPtr opt =
      armnn::Optimize(*net, {armnn::Compute::CpuRef}, runtime->GetDeviceSpec());
  armnn::NetworkId id;
  runtime->LoadNetwork(id, std::move(opt));
  const auto in_names = parser->GetSubgraphInputTensorNames(0);
  const auto in = parser->GetNetworkInputBindingInfo(0, in_names.at(0));
  armnn::InputTensors inputs{{in.first, armnn::ConstTensor(in.second, x.data())}};
  const auto names = parser->GetSubgraphOutputTensorNames(0);
  std::vector<std::vector<float>> values(names.size());
  armnn::OutputTensors outputs;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto b = parser->GetNetworkOutputBindingInfo(0, names[k]);
    values[k].resize(b.second.GetNumElements());
    outputs.push_back({b.first, armnn::Tensor(b.second, values[k].data())});
  }
  runtime->EnqueueWorkload(id, inputs, outputs);
  std::printf("{");
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::printf("%s\"%s\": [", k ? ", " : "", names[k].c_str());
    for (std::size_t i = 0; i < values[k].size(); ++i)
      std::printf("%s%.9g", i ? ", " : "", values[k][i]);
    std::printf("]");
  }
  std::printf("}\n");
  return 0;
}
