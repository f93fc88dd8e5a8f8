#include "schema.hpp"

namespace tograsp::tflite::detail {

Options read_options(Reader& r, const Table* t, int32_t code, const std::string& what) {
  Options o;
  if (!t) return o;
  auto padding = [&](int id) { return r.scalar<int8_t>(t, id, 0, what) == 0; };  // SAME = 0
  auto i32 = [&](int id, int32_t fallback) { return r.scalar<int32_t>(t, id, fallback, what); };
  auto i8 = [&](int id) { return r.scalar<int8_t>(t, id, 0, what); };
  auto flag = [&](int id) { return r.scalar<uint8_t>(t, id, 0, what) != 0; };
  switch (code) {
    case kConv2d:
      o.same_padding = padding(0), o.stride_w = i32(1, 1), o.stride_h = i32(2, 1);
      o.activation = i8(3), o.dilation_w = i32(4, 1), o.dilation_h = i32(5, 1);
      break;
    case kDepthwiseConv2d:
      o.same_padding = padding(0), o.stride_w = i32(1, 1), o.stride_h = i32(2, 1);
      o.depth_multiplier = i32(3, 1), o.activation = i8(4);
      o.dilation_w = i32(5, 1), o.dilation_h = i32(6, 1);
      break;
    case kMaxPool2d:
      o.same_padding = padding(0), o.stride_w = i32(1, 1), o.stride_h = i32(2, 1);
      o.filter_w = i32(3, 1), o.filter_h = i32(4, 1), o.activation = i8(5);
      break;
    case kFullyConnected:
      o.activation = i8(0), o.keep_dims = flag(2);
      if (i8(1) != 0) r.fail(what, "the DEFAULT weights format");
      break;
    case kConcatenation:
      o.axis = i32(0, 0), o.activation = i8(1);
      break;
    case kAdd:
      o.activation = i8(0);
      break;
    case kReshape:
      o.new_shape = r.values<int32_t>(t, 0, what);
      break;
    case kResizeBilinear:
      o.align_corners = flag(2), o.half_pixel_centers = flag(3);
      break;
    case kMean:
      o.keep_dims = flag(0);
      break;
    default:
      break;
  }
  if (o.stride_w < 1 || o.stride_h < 1 || o.dilation_w < 1 || o.dilation_h < 1 || o.filter_w < 1 ||
      o.filter_h < 1 || o.depth_multiplier < 1)
    r.fail(what, "strides, dilations, filter sizes and depth multiplier of at least 1");
  if (o.activation < kNone || o.activation > kTanh)
    r.fail(what, "a fused activation NONE, RELU, RELU_N1_TO_1, RELU6 or TANH");
  return o;
}

}  // namespace tograsp::tflite::detail
