// The TFLite loader op by op on tiny models written here with FlatBufferBuilder (field ids as in
// tensorflow/lite/schema/schema.fbs), against results worked out by hand; and its refusals.
#include <flatbuffers/flatbuffers.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/tflite/model.hpp"

namespace fb = flatbuffers;
using tograsp::core::InputError;
using tograsp::tflite::Array;
using tograsp::tflite::Model;

namespace {

constexpr fb::voffset_t field(int id) {
  return static_cast<fb::voffset_t>(4 + 2 * id);
}

enum : int8_t { kF32 = 0, kF16 = 1, kI32 = 2 };

struct TensorSpec {
  std::vector<int32_t> shape;
  int8_t type = kF32;
  std::vector<uint8_t> data;  // empty: computed
};

// An options field: id, width in bytes (1 or 4) and value.
struct Field {
  int id, bytes, value;
};

struct OpSpec {
  int32_t code;
  std::vector<int32_t> in, out;
  std::vector<Field> options;
  std::string custom;
};

template <typename T>
std::vector<uint8_t> raw(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}
TensorSpec f32(std::vector<int32_t> shape, std::vector<float> data = {}) {
  return {std::move(shape), kF32, raw(data)};
}
TensorSpec i32(std::vector<int32_t> shape, std::vector<int32_t> data) {
  return {std::move(shape), kI32, raw(data)};
}
// IEEE half precision of small exact values (what a converter writes for fp16 weights).
uint16_t half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  if ((x & 0x7fffffff) == 0) return static_cast<uint16_t>(x >> 16);
  const uint32_t sign = (x >> 16) & 0x8000, exp = ((x >> 23) & 0xff) - 127 + 15;
  return static_cast<uint16_t>(sign | (exp << 10) | ((x >> 13) & 0x3ff));
}
TensorSpec f16(std::vector<int32_t> shape, const std::vector<float>& data) {
  std::vector<uint16_t> h;
  for (const float f : data) h.push_back(half(f));
  return {std::move(shape), kF16, raw(h)};
}

std::string build(const std::vector<TensorSpec>& tensors, const std::vector<OpSpec>& ops,
                  const std::vector<int32_t>& inputs, const std::vector<int32_t>& outputs,
                  uint32_t version = 3) {
  fb::FlatBufferBuilder b;
  b.ForceDefaults(true);
  std::vector<fb::Offset<void>> buffers, tensor_tables, codes, op_tables;
  auto table = [&](const std::function<void()>& fields) {
    const auto start = b.StartTable();
    fields();
    return fb::Offset<void>(b.EndTable(start));
  };
  buffers.push_back(table([] {}));
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    const TensorSpec& t = tensors[i];
    uint32_t buffer = 0;
    if (!t.data.empty()) {
      const auto data = b.CreateVector(t.data);
      buffers.push_back(table([&] { b.AddOffset(field(0), data); }));
      buffer = static_cast<uint32_t>(buffers.size() - 1);
    }
    const auto shape = b.CreateVector(t.shape);
    const auto name = b.CreateString("t" + std::to_string(i));
    tensor_tables.push_back(table([&] {
      b.AddOffset(field(0), shape);
      b.AddElement<int8_t>(field(1), t.type, -1);
      b.AddElement<uint32_t>(field(2), buffer, 1);
      b.AddOffset(field(3), name);
    }));
  }
  for (uint32_t k = 0; k < ops.size(); ++k) {
    const OpSpec& o = ops[k];
    const auto custom = b.CreateString(o.custom);
    codes.push_back(table([&] {
      b.AddElement<int8_t>(field(0), static_cast<int8_t>(std::min(o.code, 127)), -1);
      b.AddOffset(field(1), custom);
      b.AddElement<int32_t>(field(3), o.code, -1);
    }));
    const auto options = table([&] {
      for (const Field& f : o.options) {
        if (f.bytes == 1)
          b.AddElement<int8_t>(field(f.id), static_cast<int8_t>(f.value), -1);
        else
          b.AddElement<int32_t>(field(f.id), f.value, -1);
      }
    });
    const auto in = b.CreateVector(o.in), out = b.CreateVector(o.out);
    op_tables.push_back(table([&] {
      b.AddElement<uint32_t>(field(0), k, 1);
      b.AddOffset(field(1), in);
      b.AddOffset(field(2), out);
      b.AddOffset(field(4), options);
    }));
  }
  const auto tv = b.CreateVector(tensor_tables), ov = b.CreateVector(op_tables);
  const auto iv = b.CreateVector(inputs), outv = b.CreateVector(outputs);
  const auto graph = table([&] {
    b.AddOffset(field(0), tv);
    b.AddOffset(field(1), iv);
    b.AddOffset(field(2), outv);
    b.AddOffset(field(3), ov);
  });
  const auto cv = b.CreateVector(codes), gv = b.CreateVector(std::vector{graph});
  const auto bv = b.CreateVector(buffers);
  const auto root = table([&] {
    b.AddElement<uint32_t>(field(0), version, 0);
    b.AddOffset(field(1), cv);
    b.AddOffset(field(2), gv);
    b.AddOffset(field(4), bv);
  });
  b.Finish(root, "TFL3");
  return std::string(reinterpret_cast<const char*>(b.GetBufferPointer()), b.GetSize());
}

// One operator on graph input tensor 0, output tensor `out`.
std::vector<float> run_one(const std::vector<TensorSpec>& tensors, const OpSpec& op,
                           const std::vector<float>& input, std::vector<int64_t>* shape = nullptr) {
  const Model m = Model::parse(build(tensors, {op}, {0}, {op.out[0]}), "op.tflite");
  std::vector<int64_t> in_shape(tensors[0].shape.begin(), tensors[0].shape.end());
  const auto out = m.run({Array{in_shape, input}});
  if (shape) *shape = out[0].shape;
  return out[0].data;
}

void expect_values(const std::vector<float>& got, const std::vector<float>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-5) << "value " << i;
}

constexpr int kAdd = 0, kConcat = 2, kConv = 3, kDepthwise = 4, kDequantize = 6, kFc = 9,
              kLogistic = 14, kMaxPool = 17, kReshape = 22, kResize = 23, kPad = 34, kMean = 40,
              kPrelu = 54;
constexpr int kSame = 0, kValid = 1, kRelu = 1, kRelu6 = 3;

}  // namespace

// SAME with an even kernel pads after, not before (TFLite's asymmetric padding): a 2x2 sum of
// ones over 1..9 with bias 0.5, at strides 1 and 2; weights in fp16 through a DEQUANTIZE.
TEST(TfliteOps, Conv2dSamePaddingGoesAfterAndFp16WeightsAreFolded) {
  const std::vector<float> x = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  for (const int stride : {1, 2}) {
    const std::vector<TensorSpec> t = {
        f32({1, 3, 3, 1}), f16({1, 2, 2, 1}, {1, 1, 1, 1}), f32({1, 2, 2, 1}), f32({1}, {0.5f}),
        f32(stride == 1 ? std::vector{1, 3, 3, 1} : std::vector{1, 2, 2, 1})};
    const OpSpec deq{kDequantize, {1}, {2}, {}, ""};
    const OpSpec conv{kConv, {0, 2, 3}, {4}, {{0, 1, kSame}, {1, 4, stride}, {2, 4, stride}}, ""};
    const Model m = Model::parse(build(t, {deq, conv}, {0}, {4}), "conv.tflite");
    EXPECT_EQ(m.operator_count(), 1u);  // the DEQUANTIZE ran at load
    const auto y = m.run({Array{{1, 3, 3, 1}, x}})[0].data;
    if (stride == 1)
      expect_values(y, {12.5, 16.5, 9.5, 24.5, 28.5, 15.5, 15.5, 17.5, 9.5});
    else
      expect_values(y, {12.5, 9.5, 15.5, 9.5});
  }
}

TEST(TfliteOps, Conv2dMixesChannelsAndFusesRelu) {
  // Two input channels, two filters [1, -1] and [0, 2] (1x1), bias [0, -5]: per pixel
  // (a, b) -> (relu(a - b), relu(2b - 5)).
  const std::vector<TensorSpec> t = {f32({1, 1, 2, 2}), f32({2, 1, 1, 2}, {1, -1, 0, 2}),
                                     f32({2}, {0, -5}), f32({1, 1, 2, 2})};
  const OpSpec conv{
      kConv, {0, 1, 2}, {3}, {{0, 1, kValid}, {1, 4, 1}, {2, 4, 1}, {3, 1, kRelu}}, ""};
  expect_values(run_one(t, conv, {3, 1, 1, 4}), {2, 0, 0, 3});
}

TEST(TfliteOps, DepthwiseConvOrdersOutputsByChannelThenMultiplier) {
  const std::vector<TensorSpec> t = {f32({1, 1, 1, 2}), f32({1, 1, 1, 4}, {10, 20, 30, 40}),
                                     f32({1, 1, 1, 4})};
  const OpSpec dw{
      kDepthwise, {0, 1, -1}, {2}, {{0, 1, kValid}, {1, 4, 1}, {2, 4, 1}, {3, 4, 2}}, ""};
  expect_values(run_one(t, dw, {1, 2}), {10, 20, 60, 80});
}

// SAME max pooling ignores the padding (-inf, not 0): all-negative inputs stay negative.
TEST(TfliteOps, MaxPoolSamePadsWithMinusInfinity) {
  const std::vector<TensorSpec> t = {f32({1, 3, 3, 1}), f32({1, 2, 2, 1})};
  const OpSpec pool{
      kMaxPool, {0}, {1}, {{0, 1, kSame}, {1, 4, 2}, {2, 4, 2}, {3, 4, 2}, {4, 4, 2}}, ""};
  expect_values(run_one(t, pool, {-1, -2, -3, -4, -5, -6, -7, -8, -9}), {-1, -3, -7, -9});
}

TEST(TfliteOps, AddBroadcastsAndFusesRelu6) {
  const std::vector<TensorSpec> t = {f32({1, 3}), f32({3}, {5, -10, 1}), f32({1, 3})};
  expect_values(run_one(t, {kAdd, {0, 1}, {2}, {{0, 1, kRelu6}}, ""}, {1, 2, 9}), {6, 0, 6});
}

TEST(TfliteOps, PadTakesBeforeAndAfterPerDimension) {
  const std::vector<TensorSpec> t = {f32({1, 1, 2, 1}), i32({4, 2}, {0, 0, 1, 0, 0, 2, 0, 0}),
                                     f32({1, 2, 4, 1})};
  expect_values(run_one(t, {kPad, {0, 1}, {2}, {}, ""}, {7, 8}), {0, 0, 0, 0, 7, 8, 0, 0});
}

TEST(TfliteOps, PreluScalesOnlyNegatives) {
  const std::vector<TensorSpec> t = {f32({1, 1, 1, 2}), f32({1, 1, 2}, {0.5f, 0.1f}),
                                     f32({1, 1, 1, 2})};
  expect_values(run_one(t, {kPrelu, {0, 1}, {2}, {}, ""}, {-2, 3}), {-1, 3});
  expect_values(run_one(t, {kPrelu, {0, 1}, {2}, {}, ""}, {4, -10}), {4, -1});
}

TEST(TfliteOps, ReshapeFromItsShapeTensorOrItsOptions) {
  std::vector<int64_t> shape;
  const std::vector<TensorSpec> a = {f32({1, 2, 2, 1}), i32({2}, {1, -1}), f32({1, 4})};
  expect_values(run_one(a, {kReshape, {0, 1}, {2}, {}, ""}, {1, 2, 3, 4}, &shape), {1, 2, 3, 4});
  EXPECT_EQ(shape, (std::vector<int64_t>{1, 4}));
  const std::vector<TensorSpec> b = {f32({1, 2, 2, 1}), f32({4, 1})};
  run_one(b, {kReshape, {0}, {1}, {}, ""}, {1, 2, 3, 4}, &shape);  // the output's declared shape
  EXPECT_EQ(shape, (std::vector<int64_t>{4, 1}));
}

// The three coordinate rules of RESIZE_BILINEAR on [0, 1] widened to 4.
TEST(TfliteOps, ResizeBilinearFollowsItsCornerFlags) {
  const std::vector<TensorSpec> t = {f32({1, 1, 2, 1}), i32({2}, {1, 4}), f32({1, 1, 4, 1})};
  expect_values(run_one(t, {kResize, {0, 1}, {2}, {}, ""}, {0, 1}), {0, 0.5, 1, 1});
  expect_values(run_one(t, {kResize, {0, 1}, {2}, {{2, 1, 1}}, ""}, {0, 1}),
                {0, 1 / 3.f, 2 / 3.f, 1});
  expect_values(run_one(t, {kResize, {0, 1}, {2}, {{3, 1, 1}}, ""}, {0, 1}), {0, 0.25, 0.75, 1});
}

TEST(TfliteOps, ConcatenationOnANegativeAxis) {
  const std::vector<TensorSpec> t = {f32({1, 1, 1, 2}), f32({1, 1, 1, 1}, {9}), f32({1, 1, 1, 3})};
  expect_values(run_one(t, {kConcat, {0, 1}, {2}, {{0, 4, -1}}, ""}, {1, 2}), {1, 2, 9});
}

TEST(TfliteOps, FullyConnectedFlattensItsInput) {
  const std::vector<TensorSpec> t = {f32({1, 1, 1, 3}), f32({2, 3}, {1, 0, 1, 0, 1, 0}),
                                     f32({2}, {0.5f, -1}), f32({1, 2})};
  std::vector<int64_t> shape;
  expect_values(run_one(t, {kFc, {0, 1, 2}, {3}, {}, ""}, {1, 2, 3}, &shape), {4.5, 1});
  EXPECT_EQ(shape, (std::vector<int64_t>{1, 2}));
}

TEST(TfliteOps, LogisticAndMean) {
  expect_values(run_one({f32({1, 2}), f32({1, 2})}, {kLogistic, {0}, {1}, {}, ""}, {0, 100}),
                {0.5, 1});
  const std::vector<TensorSpec> t = {f32({1, 2, 2, 1}), i32({2}, {1, 2}), f32({1, 1})};
  expect_values(run_one(t, {kMean, {0, 1}, {2}, {}, ""}, {1, 2, 3, 4}), {2.5});
}

TEST(TfliteModel, ReportsItsInputsAndOutputs) {
  const Model m = Model::parse(
      build({f32({1, 2}), f32({1, 2})}, {{kLogistic, {0}, {1}, {}, ""}}, {0}, {1}), "m.tflite");
  ASSERT_EQ(m.inputs().size(), 1u);
  EXPECT_EQ(m.inputs()[0].name, "t0");
  EXPECT_EQ(m.inputs()[0].shape, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(m.outputs()[0].name, "t1");
  TOGRASP_EXPECT_THROW_MSG(m.run({Array{{1, 3}, {1, 2, 3}}}), InputError,
                           "input t0: expected shape [1,2]");
  TOGRASP_EXPECT_THROW_MSG(m.run({}), InputError, "1 arrays (got 0)");
}

TEST(TfliteModel, RefusesWhatItCannotRun) {
  const std::vector<TensorSpec> t = {f32({1, 2}), f32({1, 2})};
  TOGRASP_EXPECT_THROW_MSG(Model::parse(build(t, {{99, {0}, {1}, {}, ""}}, {0}, {1}), "sq.tflite"),
                           InputError,
                           "sq.tflite: operator 0: expected an operator this loader runs");
  TOGRASP_EXPECT_THROW_MSG(Model::parse(build(t, {{99, {0}, {1}, {}, ""}}, {0}, {1}), "sq.tflite"),
                           InputError, "not builtin code 99");
  TOGRASP_EXPECT_THROW_MSG(
      Model::parse(build(t, {{32, {0}, {1}, {}, "MyOp"}}, {0}, {1}), "c.tflite"), InputError,
      "the custom op MyOp");
  TOGRASP_EXPECT_THROW_MSG(
      Model::parse(build(t, {{kLogistic, {0}, {5}, {}, ""}}, {0}, {1}), "i.tflite"), InputError,
      "a tensor index below 2 (got 5)");
  TOGRASP_EXPECT_THROW_MSG(
      Model::parse(
          build({f32({2, 2}, {1, 2, 3}), f32({2, 2})}, {{kLogistic, {0}, {1}, {}, ""}}, {0}, {1}),
          "b.tflite"),
      InputError, "tensor 0: expected 16 bytes for shape [2,2] (the buffer holds 12)");
  TOGRASP_EXPECT_THROW_MSG(
      Model::parse(build(t, {{kLogistic, {0}, {1}, {}, ""}}, {0}, {1}, 2), "v.tflite"), InputError,
      "schema version 3 (got 2)");
  TOGRASP_EXPECT_THROW_MSG(Model::parse("not a model at all", "x.tflite"), InputError,
                           "x.tflite: expected a TFLite model");
  TOGRASP_EXPECT_THROW_MSG(Model::load("/nonexistent/m.tflite"), InputError,
                           "/nonexistent/m.tflite");
}

// Every prefix of a valid file, and every single-byte corruption of it, is refused with an
// InputError or parsed; none reads out of bounds (the sanitizer builds run this too).
TEST(TfliteModel, TruncatedOrCorruptFilesAreRefusedCleanly) {
  const std::string good =
      build({f32({1, 3, 3, 1}), f32({1, 2, 2, 1}, {1, 1, 1, 1}), f32({1, 3, 3, 1})},
            {{kConv, {0, 1, -1}, {2}, {{0, 1, kSame}, {1, 4, 1}, {2, 4, 1}}, ""}}, {0}, {2});
  ASSERT_NO_THROW(Model::parse(good, "good.tflite"));
  int refused = 0;
  for (std::size_t n = 0; n < good.size(); ++n) {
    try {
      Model::parse(good.substr(0, n), "cut.tflite");
    } catch (const InputError&) {
      ++refused;
    }
  }
  EXPECT_EQ(refused, static_cast<int>(good.size()));  // the root offset needs the whole file
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0xa5);
    try {
      const Model m = Model::parse(bad, "flip.tflite");
      std::vector<Array> in;
      for (const auto& info : m.inputs()) {
        int64_t n = 1;
        for (const int64_t d : info.shape) n *= d;
        if (n > 1000) throw InputError("too big to try");
        in.push_back({info.shape, std::vector<float>(static_cast<std::size_t>(n), 1.f)});
      }
      m.run(in);
    } catch (const InputError&) {
    }
  }
}

// The MediaPipe Hands models that scripts/install-deps.sh installs (skipped without them):
// every operator they use loads, and the tensors are the ones docs/hands.md describes.
TEST(TfliteModel, TheMediaPipeHandsModelsLoad) {
  const std::filesystem::path dir = std::filesystem::path(TOGRASP_MODELS_DIR) / "mediapipe";
  if (!std::filesystem::exists(dir / "VERSION"))
    GTEST_SKIP() << dir << " absent (scripts/install-deps.sh)";
  for (const char* name : {"hand_landmark_full", "hand_landmark_lite"}) {
    const Model m = Model::load(dir / (std::string(name) + ".tflite"));
    ASSERT_EQ(m.inputs().size(), 1u) << name;
    EXPECT_EQ(m.inputs()[0].shape, (std::vector<int64_t>{1, 224, 224, 3})) << name;
    ASSERT_EQ(m.outputs().size(), 4u) << name;
    const auto out = m.run({Array{{1, 224, 224, 3}, std::vector<float>(224 * 224 * 3, 0.5f)}});
    EXPECT_EQ(out[0].shape, (std::vector<int64_t>{1, 63})) << name;
    EXPECT_EQ(out[3].shape, (std::vector<int64_t>{1, 63})) << name;
    EXPECT_LT(out[1].data[0], 0.5) << name << ": a hand's presence in a flat grey image";
  }
  for (const char* name : {"palm_detection_full", "palm_detection_lite"}) {
    const Model m = Model::load(dir / (std::string(name) + ".tflite"));
    EXPECT_EQ(m.inputs()[0].shape, (std::vector<int64_t>{1, 192, 192, 3})) << name;
    const auto out = m.run({Array{{1, 192, 192, 3}, std::vector<float>(192 * 192 * 3, 0.5f)}});
    ASSERT_EQ(out.size(), 2u) << name;
    EXPECT_EQ(out[0].shape, (std::vector<int64_t>{1, 2016, 18})) << name;
    EXPECT_EQ(out[1].shape, (std::vector<int64_t>{1, 2016, 1})) << name;
  }
}
