#pragma once
// The parts of TFLite's schema (tensorflow/lite/schema/schema.fbs) that the loader reads, and a
// reader that verifies every table of an untrusted buffer before it touches it (private).
#include <flatbuffers/flatbuffers.h>
#include <fmt/format.h>
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tograsp/core/error.hpp"

namespace tograsp::tflite::detail {

namespace fb = flatbuffers;
using Table = fb::Table;
using core::InputError;

// Builtin operator codes and enums of tensorflow/lite/schema/schema.fbs.
enum Op : int32_t {
  kAdd = 0,
  kConcatenation = 2,
  kConv2d = 3,
  kDepthwiseConv2d = 4,
  kDequantize = 6,
  kFullyConnected = 9,
  kLogistic = 14,
  kMaxPool2d = 17,
  kRelu = 19,
  kRelu6 = 21,
  kReshape = 22,
  kResizeBilinear = 23,
  kPad = 34,
  kMean = 40,
  kPrelu = 54,
};
inline const std::map<int32_t, std::string> kOpNames = {
    {kAdd, "ADD"},
    {kConcatenation, "CONCATENATION"},
    {kConv2d, "CONV_2D"},
    {kDepthwiseConv2d, "DEPTHWISE_CONV_2D"},
    {kDequantize, "DEQUANTIZE"},
    {kFullyConnected, "FULLY_CONNECTED"},
    {kLogistic, "LOGISTIC"},
    {kMaxPool2d, "MAX_POOL_2D"},
    {kRelu, "RELU"},
    {kRelu6, "RELU6"},
    {kReshape, "RESHAPE"},
    {kResizeBilinear, "RESIZE_BILINEAR"},
    {kPad, "PAD"},
    {kMean, "MEAN"},
    {kPrelu, "PRELU"},
};
enum TensorType : int8_t { kFloat32 = 0, kFloat16 = 1, kInt32 = 2 };
enum Activation : int8_t { kNone = 0, kActRelu = 1, kReluN1To1 = 2, kActRelu6 = 3, kTanh = 4 };
inline constexpr int32_t kCustom = 32;

inline constexpr fb::voffset_t field(int id) {
  return static_cast<fb::voffset_t>(4 + 2 * id);
}

// Reads the tables of an untrusted buffer, verifying each table, vector and string before it is
// touched, so that a truncated or hostile file is refused rather than read out of bounds.
class Reader {
 public:
  Reader(const std::string& bytes, std::string name)
      : data_(reinterpret_cast<const uint8_t*>(bytes.data())),
        size_(bytes.size()),
        verifier_(data_, size_),
        name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& expected) const {
    throw InputError(name_, field, expected);
  }

  const Table* root() {
    if (size_ < 8 || !fb::BufferHasIdentifier(data_, "TFL3"))
      fail("", "a TFLite model (a flatbuffer with the identifier TFL3)");
    const fb::uoffset_t o = verifier_.VerifyOffset(0);
    if (!o) fail("root table", "an offset inside the file");
    return checked(reinterpret_cast<const Table*>(data_ + o), "root table");
  }

  template <typename T>
  T scalar(const Table* t, int id, T fallback, const std::string& what) {
    if (!t->VerifyField<T>(verifier_, field(id), sizeof(T))) fail(what, "a field inside the file");
    return t->GetField<T>(field(id), fallback);
  }

  const Table* table(const Table* t, int id, const std::string& what) {
    if (!t->VerifyOffset(verifier_, field(id))) fail(what, "a table inside the file");
    const auto* child = t->GetPointer<const Table*>(field(id));
    return child ? checked(child, what) : nullptr;
  }

  std::vector<const Table*> tables(const Table* t, int id, const std::string& what) {
    const auto* v = vector<fb::uoffset_t>(t, id, what);
    std::vector<const Table*> out;
    if (!v) return out;
    for (fb::uoffset_t i = 0; i < v->size(); ++i) {
      const uint8_t* slot = v->Data() + i * sizeof(fb::uoffset_t);
      const fb::uoffset_t o = verifier_.VerifyOffset(static_cast<std::size_t>(slot - data_));
      if (!o) fail(fmt::format("{} {}", what, i), "an offset inside the file");
      out.push_back(
          checked(reinterpret_cast<const Table*>(slot + o), fmt::format("{} {}", what, i)));
    }
    return out;
  }

  template <typename T>
  std::vector<T> values(const Table* t, int id, const std::string& what) {
    const auto* v = vector<T>(t, id, what);
    std::vector<T> out;
    if (v) out.assign(v->begin(), v->end());
    return out;
  }

  // The bytes of a [ubyte] field (empty if absent).
  std::pair<const uint8_t*, std::size_t> bytes(const Table* t, int id, const std::string& what) {
    const auto* v = vector<uint8_t>(t, id, what);
    if (!v) return {nullptr, 0};
    return {v->Data(), v->size()};
  }

  std::string string(const Table* t, int id, const std::string& what) {
    if (!t->VerifyOffset(verifier_, field(id))) fail(what, "a string inside the file");
    const auto* s = t->GetPointer<const fb::String*>(field(id));
    if (!s) return "";
    if (!verifier_.VerifyString(s)) fail(what, "a string inside the file");
    return s->str();
  }

 private:
  const Table* checked(const Table* t, const std::string& what) {
    if (!t->VerifyTableStart(verifier_)) fail(what, "a table inside the file");
    verifier_.EndTable();
    return t;
  }

  template <typename T>
  const fb::Vector<T>* vector(const Table* t, int id, const std::string& what) {
    if (!t->VerifyOffset(verifier_, field(id))) fail(what, "a vector inside the file");
    const auto* v = t->GetPointer<const fb::Vector<T>*>(field(id));
    if (v && !verifier_.VerifyVector(v)) fail(what, "a vector inside the file");
    return v;
  }

  const uint8_t* data_;
  std::size_t size_;
  fb::Verifier verifier_;
  std::string name_;
};

// The options of the operators we run, from their tables in schema.fbs (absent fields keep
// the schema's defaults).
struct Options {
  bool same_padding = true;
  int stride_w = 1, stride_h = 1, dilation_w = 1, dilation_h = 1;
  int filter_w = 1, filter_h = 1;
  int depth_multiplier = 1;
  int8_t activation = kNone;
  int axis = 0;
  bool keep_dims = false;
  bool align_corners = false, half_pixel_centers = false;
  std::vector<int32_t> new_shape;
};

struct Node {
  int32_t code = 0;
  std::string label;  // "operator 12 (CONV_2D)"
  std::vector<int32_t> in, out;
  Options opt;
  torch::Tensor kernel;  // a convolution's constant weights, already in LibTorch's layout
};

// The options of operator `code` from its options table `t` (null: the defaults). Throws
// InputError (through the reader) for values the kernels do not take.
Options read_options(Reader& r, const Table* t, int32_t code, const std::string& what);

}  // namespace tograsp::tflite::detail
