#pragma once
// A TFLite model file (flatbuffer schema version 3, identifier "TFL3") read with libflatbuffers
// and run as LibTorch operations on the CPU, in float32 and without gradients. It covers the
// operators of the MediaPipe Hands models (kSupportedOps); docs/hands.md says how each one
// maps onto LibTorch.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tograsp::tflite {

// A dense float32 array, row-major in TFLite's layout (images NHWC).
struct Array {
  std::vector<int64_t> shape;
  std::vector<float> data;
};

struct TensorInfo {
  std::string name;
  std::vector<int64_t> shape;
};

// Files above this are refused before a byte is read.
inline constexpr std::uintmax_t kMaxModelBytes = 256ull << 20;

// The builtin operators this loader runs, by their TFLite names.
extern const std::vector<std::string> kSupportedOps;

class Model {
 public:
  // Reads and checks `path`. Throws core::InputError naming the file for a missing, oversized,
  // truncated or non-TFLite file or an inconsistent graph (a tensor index out of range, a
  // constant whose bytes do not match its shape), and naming the operator for one this loader
  // does not run.
  static Model load(const std::filesystem::path& path);
  // As load, from the file's bytes; `name` stands for the file in messages.
  static Model parse(std::string bytes, const std::string& name);

  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  const std::vector<TensorInfo>& inputs() const;
  const std::vector<TensorInfo>& outputs() const;
  // Operators left to run per call once constant subgraphs (DEQUANTIZE of the fp16 weights)
  // have been folded at load.
  std::size_t operator_count() const;

  // Runs the graph on `inputs` (one per inputs(), each with its declared shape) and returns
  // the outputs in the order of outputs(). Throws core::InputError on a missing or misshapen
  // input. Safe to call from several threads at once.
  std::vector<Array> run(const std::vector<Array>& inputs) const;

 private:
  struct Impl;
  explicit Model(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tograsp::tflite
