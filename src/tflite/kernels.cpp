#include "kernels.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace tograsp::tflite::detail {

torch::Tensor activate(const torch::Tensor& x, int8_t a) {
  switch (a) {
    case kActRelu:
      return torch::relu(x);
    case kReluN1To1:
      return x.clamp(-1, 1);
    case kActRelu6:
      return x.clamp(0, 6);
    case kTanh:
      return torch::tanh(x);
    default:
      return x;
  }
}

// TFLite's SAME padding: the output is ceil(in / stride) and the missing rows go mostly after.
std::pair<int64_t, int64_t> same_padding(int64_t in, int64_t k, int64_t stride, int64_t dilation) {
  const int64_t out = (in + stride - 1) / stride;
  const int64_t total = std::max<int64_t>((out - 1) * stride + (k - 1) * dilation + 1 - in, 0);
  return {total / 2, total - total / 2};
}

// NHWC → NCHW view (channels-last memory, which LibTorch's convolutions take as is) and back.
torch::Tensor nchw(const torch::Tensor& x) {
  return x.permute({0, 3, 1, 2});
}
torch::Tensor nhwc(const torch::Tensor& x) {
  return x.permute({0, 2, 3, 1});
}

// Refuses a result of `shape` larger than any tensor of the models we run (2^26 values, 256 MB of
// floats) before it is allocated: a file's window, padding or resize size can ask for gigabytes.
void check_result(const std::vector<int64_t>& shape, const std::string& file,
                  const std::string& op) {
  constexpr int64_t kMaxValues = int64_t{1} << 26;
  int64_t values = 1;
  for (const int64_t d : shape) {
    if (d > 0 && values > kMaxValues / d)
      throw InputError(file, op,
                       fmt::format("a result of at most {} values (got [{}])", kMaxValues,
                                   fmt::join(shape, ",")));
    values *= d;
  }
}

// Pads an NCHW tensor for a k_h x k_w window as SAME asks (nothing for VALID).
torch::Tensor pad_window(const torch::Tensor& x, const Options& o, int64_t kh, int64_t kw,
                         double value, const std::string& file, const std::string& op) {
  if (!o.same_padding) return x;
  const auto [top, bottom] = same_padding(x.size(2), kh, o.stride_h, o.dilation_h);
  const auto [left, right] = same_padding(x.size(3), kw, o.stride_w, o.dilation_w);
  if (top + bottom + left + right == 0) return x;
  check_result({x.size(0), x.size(1), x.size(2) + top + bottom, x.size(3) + left + right}, file,
               op);
  return torch::constant_pad_nd(x, {left, right, top, bottom}, value);
}

// Source rows (or columns) of a bilinear resize and their weights, as TFLite computes them.
Taps resize_taps(int64_t in, int64_t out, const Options& o) {
  std::vector<int64_t> lo(out), hi(out);
  std::vector<float> w(out);
  const double scale = o.align_corners && out > 1 ? static_cast<double>(in - 1) / (out - 1)
                                                  : static_cast<double>(in) / out;
  for (int64_t i = 0; i < out; ++i) {
    const double src = o.half_pixel_centers ? (i + 0.5) * scale - 0.5 : i * scale;
    const double f = std::floor(src);
    lo[i] = std::clamp<int64_t>(static_cast<int64_t>(f), 0, in - 1);
    hi[i] = std::clamp<int64_t>(static_cast<int64_t>(f) + 1, 0, in - 1);
    w[i] = static_cast<float>(src - f);
  }
  return {torch::tensor(lo), torch::tensor(hi), torch::tensor(w)};
}

std::vector<int64_t> int_values(const torch::Tensor& t) {
  const auto c = t.to(torch::kLong).contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

}  // namespace tograsp::tflite::detail
