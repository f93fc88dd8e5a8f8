#include "tograsp/tflite/model.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

#include "kernels.hpp"
#include "schema.hpp"

namespace tograsp::tflite {

using namespace detail;  // the loader is written in the schema's terms

const std::vector<std::string> kSupportedOps = [] {
  std::vector<std::string> names;
  for (const auto& [code, name] : kOpNames) names.push_back(name);
  return names;
}();

struct Model::Impl {
  std::string name;
  std::vector<std::vector<int64_t>> shapes;  // declared, per tensor
  std::vector<std::string> tensor_names;
  std::vector<torch::Tensor> constants;  // undefined where the tensor is computed
  std::vector<int32_t> input_ids, output_ids;
  std::vector<TensorInfo> inputs, outputs;
  std::vector<Node> plan;

  torch::Tensor& need(std::vector<torch::Tensor>& v, const Node& n, std::size_t k) const {
    if (k >= n.in.size() || n.in[k] < 0 || !v[static_cast<std::size_t>(n.in[k])].defined())
      throw InputError(name, n.label, fmt::format("input {} to be a computed tensor", k));
    return v[static_cast<std::size_t>(n.in[k])];
  }
  const torch::Tensor* optional(std::vector<torch::Tensor>& v, const Node& n, std::size_t k) const {
    if (k >= n.in.size() || n.in[k] < 0) return nullptr;
    return &need(v, n, k);
  }

  // TFLite's [O, kh, kw, I] (depthwise: [1, kh, kw, C*m]) as LibTorch's [O, I/groups, kh, kw].
  torch::Tensor conv_kernel(const Node& n, const torch::Tensor& w) const {
    if (w.dim() != 4)
      throw InputError(name, n.label, fmt::format("rank-4 weights (got rank {})", w.dim()));
    return (n.code == kDepthwiseConv2d ? w.permute({3, 0, 1, 2}) : w.permute({0, 3, 1, 2}))
        .contiguous();
  }

  torch::Tensor apply(const Node& n, std::vector<torch::Tensor>& v) const {
    const Options& o = n.opt;
    const torch::Tensor& x = need(v, n, 0);
    auto rank = [&](const torch::Tensor& t, int64_t r) {
      if (t.dim() != r)
        throw InputError(name, n.label, fmt::format("a rank-{} input (got rank {})", r, t.dim()));
    };
    switch (n.code) {
      case kConv2d:
      case kDepthwiseConv2d: {
        rank(x, 4);
        const torch::Tensor* b = optional(v, n, 2);
        const bool depthwise = n.code == kDepthwiseConv2d;
        const int64_t groups = depthwise ? x.size(3) : 1;
        const torch::Tensor kernel = n.kernel.defined() ? n.kernel : conv_kernel(n, need(v, n, 1));
        if (kernel.size(1) * groups != x.size(3) || (depthwise && kernel.size(0) % groups))
          throw InputError(name, n.label,
                           fmt::format("weights matching the input's {} channels", x.size(3)));
        const auto in = pad_window(nchw(x), o, kernel.size(2), kernel.size(3), 0.0, name, n.label);
        const std::vector<int64_t> stride = {o.stride_h, o.stride_w},
                                   dilation = {o.dilation_h, o.dilation_w}, none = {0, 0};
        const auto y =
            torch::conv2d(in, kernel, b ? *b : torch::Tensor(), stride, none, dilation, groups);
        return activate(nhwc(y), o.activation);
      }
      case kMaxPool2d: {
        rank(x, 4);
        const auto in = pad_window(nchw(x), o, o.filter_h, o.filter_w,
                                   -std::numeric_limits<double>::infinity(), name, n.label);
        return activate(
            nhwc(torch::max_pool2d(in, {o.filter_h, o.filter_w}, {o.stride_h, o.stride_w})),
            o.activation);
      }
      case kAdd:
        return activate(x + need(v, n, 1), o.activation);
      case kConcatenation: {
        std::vector<torch::Tensor> parts;
        for (std::size_t k = 0; k < n.in.size(); ++k) parts.push_back(need(v, n, k));
        const int64_t axis = o.axis < 0 ? o.axis + x.dim() : o.axis;
        if (axis < 0 || axis >= x.dim())
          throw InputError(name, n.label, fmt::format("an axis within rank {}", x.dim()));
        return activate(torch::cat(parts, axis), o.activation);
      }
      case kFullyConnected: {
        const torch::Tensor& w = need(v, n, 1);  // [out, in]
        rank(w, 2);
        if (x.numel() % w.size(1))
          throw InputError(name, n.label, fmt::format("an input of rows of {}", w.size(1)));
        const torch::Tensor* b = optional(v, n, 2);
        auto y = torch::linear(x.reshape({-1, w.size(1)}), w, b ? *b : torch::Tensor());
        if (o.keep_dims) {
          auto shape = x.sizes().vec();
          shape.back() = w.size(0);
          y = y.reshape(shape);
        }
        return activate(y, o.activation);
      }
      case kLogistic:
        return torch::sigmoid(x);
      case kRelu:
        return torch::relu(x);
      case kRelu6:
        return x.clamp(0, 6);
      case kPrelu: {
        const torch::Tensor& alpha = need(v, n, 1);
        return torch::relu(x) + alpha * torch::clamp_max(x, 0);
      }
      case kDequantize:
        return x.to(torch::kFloat32);
      case kReshape: {
        std::vector<int64_t> shape;
        if (const torch::Tensor* s = optional(v, n, 1))
          shape = int_values(*s);
        else if (!o.new_shape.empty())
          shape.assign(o.new_shape.begin(), o.new_shape.end());
        else
          shape = shapes[static_cast<std::size_t>(n.out[0])];
        return x.reshape(shape);
      }
      case kPad: {
        const auto p = int_values(need(v, n, 1));  // [rank, 2]
        if (static_cast<int64_t>(p.size()) != 2 * x.dim())
          throw InputError(name, n.label, fmt::format("{} paddings", 2 * x.dim()));
        std::vector<int64_t> pads;  // last dimension first, as constant_pad_nd takes them
        std::vector<int64_t> padded = x.sizes().vec();
        for (int64_t d = x.dim() - 1; d >= 0; --d) {
          if (p[2 * d] < 0 || p[2 * d + 1] < 0)
            throw InputError(name, n.label, "non-negative paddings");
          pads.push_back(p[2 * d]), pads.push_back(p[2 * d + 1]);
          padded[d] += p[2 * d] + p[2 * d + 1];
        }
        check_result(padded, name, n.label);
        return torch::constant_pad_nd(x, pads, 0.0);
      }
      case kResizeBilinear: {
        rank(x, 4);
        const auto size = int_values(need(v, n, 1));
        if (size.size() != 2 || size[0] < 1 || size[1] < 1)
          throw InputError(name, n.label, "a positive output height and width");
        check_result({x.size(0), size[0], size[1], x.size(3)}, name, n.label);
        const Taps ty = resize_taps(x.size(1), size[0], o), tx = resize_taps(x.size(2), size[1], o);
        const auto wy = ty.w.view({1, -1, 1, 1}), wx = tx.w.view({1, 1, -1, 1});
        const auto rows = x.index_select(1, ty.lo) * (1 - wy) + x.index_select(1, ty.hi) * wy;
        return rows.index_select(2, tx.lo) * (1 - wx) + rows.index_select(2, tx.hi) * wx;
      }
      case kMean: {
        auto axes = int_values(need(v, n, 1));
        for (auto& a : axes) {
          if (a < 0) a += x.dim();
          if (a < 0 || a >= x.dim())
            throw InputError(name, n.label, fmt::format("axes within rank {}", x.dim()));
        }
        return x.mean(axes, o.keep_dims);
      }
      default:
        throw InputError(name, n.label, "a supported operator");
    }
  }

  // Runs `n` on `v` and checks the result against the output's declared shape.
  void execute(const Node& n, std::vector<torch::Tensor>& v) const {
    torch::Tensor y;
    try {
      y = apply(n, v);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {  // shapes the file declares that LibTorch cannot combine
      const std::string why = e.what();  // its first line: LibTorch appends a backtrace
      throw InputError(name, n.label,
                       "inputs of compatible shapes (" + why.substr(0, why.find('\n')) + ")");
    }
    const auto id = static_cast<std::size_t>(n.out[0]);
    const auto& want = shapes[id];
    if (!want.empty() && y.sizes().vec() != want)
      throw InputError(name, n.label,
                       fmt::format("output {} of shape [{}] (computed [{}])", tensor_names[id],
                                   fmt::join(want, ","), fmt::join(y.sizes(), ",")));
    v[id] = y.contiguous();
  }
};

Model::Model(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

const std::vector<TensorInfo>& Model::inputs() const {
  return impl_->inputs;
}
const std::vector<TensorInfo>& Model::outputs() const {
  return impl_->outputs;
}
std::size_t Model::operator_count() const {
  return impl_->plan.size();
}

Model Model::load(const std::filesystem::path& path) {
  return parse(core::read_file(path, kMaxModelBytes), path.string());
}

Model Model::parse(std::string bytes, const std::string& name) {
  Reader r(bytes, name);
  auto m = std::make_unique<Impl>();
  m->name = name;
  const Table* root = r.root();
  const auto version = r.scalar<uint32_t>(root, 0, 0, "version");
  if (version != 3) r.fail("version", fmt::format("schema version 3 (got {})", version));

  std::vector<int32_t> codes;
  std::vector<std::string> custom;
  for (const Table* c : r.tables(root, 1, "operator code")) {
    // The code moved from a byte (field 0) to an int (field 3); readers take the larger.
    codes.push_back(std::max<int32_t>(r.scalar<int8_t>(c, 0, 0, "operator code"),
                                      r.scalar<int32_t>(c, 3, 0, "operator code")));
    custom.push_back(r.string(c, 1, "operator code"));
  }
  const auto subgraphs = r.tables(root, 2, "subgraph");
  if (subgraphs.size() != 1)
    r.fail("subgraphs", fmt::format("one subgraph (got {})", subgraphs.size()));
  std::vector<std::pair<const uint8_t*, std::size_t>> buffers;
  for (const Table* b : r.tables(root, 4, "buffer")) {
    buffers.push_back(r.bytes(b, 0, "buffer"));
    if (r.scalar<uint64_t>(b, 1, 0, "buffer") != 0)
      r.fail("buffer", "data inside the flatbuffer (not an external offset)");
  }

  const Table* g = subgraphs[0];
  const auto tensors = r.tables(g, 0, "tensor");
  const std::size_t count = tensors.size();
  m->shapes.resize(count);
  m->tensor_names.resize(count);
  m->constants.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::string what = fmt::format("tensor {}", i);
    for (const int32_t d : r.values<int32_t>(tensors[i], 0, what)) {
      if (d < 0) r.fail(what, "non-negative dimensions");
      m->shapes[i].push_back(d);
    }
    const auto type = r.scalar<int8_t>(tensors[i], 1, kFloat32, what);
    const auto buffer = r.scalar<uint32_t>(tensors[i], 2, 0, what);
    m->tensor_names[i] = r.string(tensors[i], 3, what);
    if (buffer >= buffers.size())
      r.fail(what, fmt::format("a buffer index below {} (got {})", buffers.size(), buffer));
    const auto [data, size] = buffers[buffer];
    if (!data || size == 0) continue;
    const std::map<int8_t, std::pair<torch::Dtype, std::size_t>> kinds = {
        {kFloat32, {torch::kFloat32, 4}},
        {kFloat16, {torch::kFloat16, 2}},
        {kInt32, {torch::kInt32, 4}}};
    const auto kind = kinds.find(type);
    if (kind == kinds.end())
      r.fail(what, fmt::format("a FLOAT32, FLOAT16 or INT32 constant (type {})", type));
    uint64_t elements = 1;
    for (const int64_t d : m->shapes[i]) {
      elements *= static_cast<uint64_t>(d);
      if (elements > size) break;  // no overflow: the product is checked against the bytes
    }
    if (elements * kind->second.second != size)
      r.fail(what, fmt::format("{} bytes for shape [{}] (the buffer holds {})",
                               elements * kind->second.second, fmt::join(m->shapes[i], ","), size));
    auto t = torch::empty(m->shapes[i], kind->second.first);
    std::memcpy(t.data_ptr(), data, size);
    m->constants[i] = t;
  }
  auto index = [&](int32_t t, const std::string& what, bool optional) {
    if ((optional && t == -1) || (t >= 0 && static_cast<std::size_t>(t) < count)) return t;
    r.fail(what, fmt::format("a tensor index below {} (got {})", count, t));
  };
  auto infos = [&](int id, const char* what, std::vector<int32_t>& ids,
                   std::vector<TensorInfo>& out) {
    for (const int32_t t : r.values<int32_t>(g, id, what)) {
      ids.push_back(index(t, what, false));
      out.push_back(
          {m->tensor_names[static_cast<std::size_t>(t)], m->shapes[static_cast<std::size_t>(t)]});
    }
  };
  infos(1, "subgraph inputs", m->input_ids, m->inputs);
  infos(2, "subgraph outputs", m->output_ids, m->outputs);
  for (const int32_t t : m->input_ids)
    if (m->constants[static_cast<std::size_t>(t)].defined())
      r.fail("subgraph inputs", "tensors without constant data");

  std::vector<torch::Tensor> folded = m->constants;
  torch::NoGradGuard no_grad;
  const auto ops = r.tables(g, 3, "operator");
  for (std::size_t k = 0; k < ops.size(); ++k) {
    Node n;
    const auto opcode = r.scalar<uint32_t>(ops[k], 0, 0, fmt::format("operator {}", k));
    if (opcode >= codes.size())
      r.fail(fmt::format("operator {}", k),
             fmt::format("an operator code index below {}", codes.size()));
    n.code = codes[opcode];
    const auto known = kOpNames.find(n.code);
    if (known == kOpNames.end())
      r.fail(
          fmt::format("operator {}", k),
          fmt::format("an operator this loader runs ({}), not {}", fmt::join(kSupportedOps, ", "),
                      n.code == kCustom ? "the custom op " + custom[opcode]
                                        : fmt::format("builtin code {}", n.code)));
    n.label = fmt::format("operator {} ({})", k, known->second);
    for (const int32_t t : r.values<int32_t>(ops[k], 1, n.label))
      n.in.push_back(index(t, n.label, true));
    for (const int32_t t : r.values<int32_t>(ops[k], 2, n.label))
      n.out.push_back(index(t, n.label, false));
    if (n.in.empty() || n.out.size() != 1) r.fail(n.label, "inputs and exactly one output");
    n.opt = read_options(r, r.table(ops[k], 4, n.label), n.code, n.label);
    // An operator of constants only (the fp16 weights' DEQUANTIZE) is computed once, here.
    const bool constant = std::all_of(n.in.begin(), n.in.end(), [&](int32_t t) {
      return t < 0 || folded[static_cast<std::size_t>(t)].defined();
    });
    if (constant) {
      m->execute(n, folded);
      continue;
    }
    const bool conv = n.code == kConv2d || n.code == kDepthwiseConv2d;
    if (conv && n.in.size() > 1 && n.in[1] >= 0 &&
        folded[static_cast<std::size_t>(n.in[1])].defined())
      n.kernel = m->conv_kernel(n, folded[static_cast<std::size_t>(n.in[1])]);
    m->plan.push_back(std::move(n));
  }
  // Only the constants the remaining operators read are kept (not the fp16 originals).
  m->constants.assign(count, torch::Tensor());
  for (const Node& n : m->plan)
    for (const int32_t t : n.in)
      if (t >= 0) m->constants[static_cast<std::size_t>(t)] = folded[static_cast<std::size_t>(t)];
  for (const int32_t t : m->output_ids)
    m->constants[static_cast<std::size_t>(t)] = folded[static_cast<std::size_t>(t)];
  return Model(std::move(m));
}

std::vector<Array> Model::run(const std::vector<Array>& inputs) const {
  const Impl& m = *impl_;
  if (inputs.size() != m.inputs.size())
    throw InputError(m.name, "inputs",
                     fmt::format("{} arrays (got {})", m.inputs.size(), inputs.size()));
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> v = m.constants;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Array& a = inputs[i];
    int64_t elements = 1;
    for (const int64_t d : a.shape) elements *= d;
    if (a.shape != m.inputs[i].shape || static_cast<int64_t>(a.data.size()) != elements)
      throw InputError(
          m.name, "input " + m.inputs[i].name,
          fmt::format("shape [{}] (got [{}] with {} values)", fmt::join(m.inputs[i].shape, ","),
                      fmt::join(a.shape, ","), a.data.size()));
    v[static_cast<std::size_t>(m.input_ids[i])] =
        torch::from_blob(const_cast<float*>(a.data.data()), a.shape, torch::kFloat32);
  }
  for (const Node& n : m.plan) m.execute(n, v);
  std::vector<Array> out;
  for (const int32_t id : m.output_ids) {
    const torch::Tensor& t = v[static_cast<std::size_t>(id)];
    if (!t.defined())
      throw InputError(m.name, "output " + m.tensor_names[static_cast<std::size_t>(id)],
                       "a tensor some operator computes");
    const auto c = t.to(torch::kFloat32).contiguous();
    out.push_back({c.sizes().vec(),
                   std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel())});
  }
  return out;
}

}  // namespace tograsp::tflite
