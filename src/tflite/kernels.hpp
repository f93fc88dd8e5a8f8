#pragma once
// Operator helpers on LibTorch tensors, as TFLite computes them (private; for the graph
// readers).
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "schema.hpp"

namespace tograsp::tflite::detail {

// `x` through a fused activation (Activation); InputError-free: read_options checked it.
torch::Tensor activate(const torch::Tensor& x, int8_t a);
// TFLite's SAME padding: the output is ceil(in / stride) and the missing rows go mostly after.
std::pair<int64_t, int64_t> same_padding(int64_t in, int64_t k, int64_t stride, int64_t dilation);
// NHWC → NCHW view (channels-last memory, which LibTorch's convolutions take as is) and back.
torch::Tensor nchw(const torch::Tensor& x);
torch::Tensor nhwc(const torch::Tensor& x);
// Refuses a result of `shape` larger than any tensor of the models we run (2^26 values, 256 MB of
// floats) before it is allocated: a file's window, padding or resize size can ask for gigabytes.
// Throws InputError naming `file` and `op`.
void check_result(const std::vector<int64_t>& shape, const std::string& file,
                  const std::string& op);
// Pads an NCHW tensor for a k_h x k_w window as SAME asks (nothing for VALID).
torch::Tensor pad_window(const torch::Tensor& x, const Options& o, int64_t kh, int64_t kw,
                         double value, const std::string& file, const std::string& op);
// Source rows (or columns) of a bilinear resize and their weights, as TFLite computes them.
struct Taps {
  torch::Tensor lo, hi, w;
};
Taps resize_taps(int64_t in, int64_t out, const Options& o);
// The values of an integer tensor.
std::vector<int64_t> int_values(const torch::Tensor& t);

}  // namespace tograsp::tflite::detail
