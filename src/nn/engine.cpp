#include "engine.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <mutex>

#include <omp.h>
#include <oneapi/dnnl/dnnl.hpp>

#include "channel_means.hpp"
#include "ilnet/error.hpp"

namespace ilnet::nn {

using dnnl::memory;
using tag = dnnl::memory::format_tag;
using dt = dnnl::memory::data_type;

struct EngineShared::Impl {
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  std::mutex mutex;
  std::map<const ConvParams*, std::vector<std::pair<memory::desc, memory>>> weights;

  // c's weights (in `user` layout) in the layout `wanted`, reordered on
  // `stream` the first time they are asked for.
  memory reordered(const ConvParams& c, const memory::desc& user, const memory::desc& wanted, dnnl::stream& stream) {
    std::lock_guard<std::mutex> lock(mutex);
    auto& made = weights[&c];
    for (const auto& [desc, m] : made)
      if (desc == wanted) return m;
    memory out(wanted, engine);
    memory in(user, engine, const_cast<float*>(c.weights.data()));
    dnnl::reorder(in, out).execute(stream, in, out);
    stream.wait();
    made.emplace_back(wanted, out);
    return out;
  }
};

EngineShared::EngineShared() : impl_(std::make_unique<Impl>()) {}
EngineShared::~EngineShared() = default;

std::size_t EngineShared::reordered_weights() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::size_t n = 0;
  for (const auto& [conv, made] : impl_->weights) n += made.size();
  return n;
}

struct Engine::Context {
  explicit Context(std::shared_ptr<EngineShared> s) : shared(std::move(s)), stream(shared->impl().engine) {}
  std::shared_ptr<EngineShared> shared;
  dnnl::stream stream;
};

struct Engine::Plan {
  std::vector<std::vector<float>> buffers;            // pooled activation buffers
  std::vector<memory> node_memory;                    // per node output (empty if not needed)
  std::vector<std::function<void(dnnl::stream&)>> steps;
  memory input;
  std::vector<int> taps;
  std::vector<Shape> shapes;
};

namespace {

memory::desc nhwc_desc(const Shape& s) { return memory::desc({s.n, s.c, s.h, s.w}, dt::f32, tag::nhwc); }

// Post-ops for an activation fused into a convolution; also the chain of
// eltwise steps for a standalone activation.
dnnl::post_ops activation_post_ops(Activation a, float k) {
  dnnl::post_ops po;
  switch (a) {
    case Activation::kRelu:
      po.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
      break;
    case Activation::kRelu6:
      po.append_eltwise(1.f, dnnl::algorithm::eltwise_clip, 0.f, 6.f);
      break;
    case Activation::kHardSwish:  // x * relu6(x + 3) / 6, then * 6k
      po.append_eltwise(1.f, dnnl::algorithm::eltwise_hardswish, 0.f, 0.f);
      if (k != 1.f / 6.f) po.append_eltwise(1.f, dnnl::algorithm::eltwise_linear, 6.f * k, 0.f);
      break;
    case Activation::kHardSigmoid:  // relu6(x + 3) * k = clip(k x + 3k, 0, 6k)
      po.append_eltwise(1.f, dnnl::algorithm::eltwise_linear, k, 3.f * k);
      po.append_eltwise(1.f, dnnl::algorithm::eltwise_clip, 0.f, 6.f * k);
      break;
    case Activation::kNone:
      break;
  }
  return po;
}

}  // namespace

Engine::Engine(const Graph& graph, std::shared_ptr<EngineShared> shared)
    : graph_(graph), context_(std::make_unique<Context>(shared ? std::move(shared) : std::make_shared<EngineShared>())) {}
Engine::~Engine() = default;

Engine::Plan& Engine::plan_for(const Shape& input, const std::vector<int>& taps) {
  const auto key = std::make_pair(std::vector<int>{input.n, input.h, input.w, input.c, omp_get_max_threads()}, taps);
  auto it = plans_.find(key);
  if (it != plans_.end()) return *it->second;

  auto plan = std::make_unique<Plan>();
  Plan& p = *plan;
  const dnnl::engine& eng = context_->shared->impl().engine;
  const int last = *std::max_element(taps.begin(), taps.end());
  p.shapes = graph_.infer_shapes(input, last);
  p.taps = taps;
  const std::vector<int> order = graph_.needed(last);
  const std::size_t count = graph_.nodes().size();

  // Liveness: the last step that reads each node; taps live to the end.
  std::vector<int> last_use(count, -1);
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int in : graph_.node(order[k]).inputs) last_use[in] = int(k);
  for (int t : taps) last_use[t] = int(order.size());

  std::vector<int> buffer_of(count, -1);
  std::vector<char> buffer_free;
  auto acquire = [&](std::size_t floats) {
    int best = -1;
    for (std::size_t b = 0; b < p.buffers.size(); ++b)
      if (buffer_free[b] && p.buffers[b].size() >= floats && (best < 0 || p.buffers[b].size() < p.buffers[best].size()))
        best = int(b);
    if (best < 0) {
      p.buffers.emplace_back(floats);
      buffer_free.push_back(0);
      return int(p.buffers.size()) - 1;
    }
    buffer_free[best] = 0;
    return best;
  };
  // Reserve all buffers first (pointers must not move), then bind memories.
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int id = order[k];
    if (graph_.node(id).kind != OpKind::kInput) buffer_of[id] = acquire(p.shapes[id].size());
    for (int in : graph_.node(id).inputs)
      if (last_use[in] == int(k) && buffer_of[in] >= 0) buffer_free[buffer_of[in]] = 1;
  }
  p.node_memory.resize(count);
  p.input = memory(nhwc_desc(input), eng, DNNL_MEMORY_NONE);
  for (int id : order) {
    if (graph_.node(id).kind == OpKind::kInput) p.node_memory[id] = p.input;
    else p.node_memory[id] = memory(nhwc_desc(p.shapes[id]), eng, p.buffers[buffer_of[id]].data());
  }

  // A convolution primitive from src to dst (weights reordered once).
  auto add_conv = [&](const ConvParams& c, const memory& src, const memory& dst, const Shape& in_shape,
                      const std::string& name) {
    const auto r = resolve(c.window, in_shape.h, in_shape.w, name);
    memory::dims wdims = c.groups == 1 ? memory::dims{c.cout, c.cin, c.window.kh, c.window.kw}
                                       : memory::dims{c.groups, c.cout / c.groups, c.cin / c.groups, c.window.kh,
                                                      c.window.kw};
    const memory::desc user_w(wdims, dt::f32, c.groups == 1 ? tag::oihw : tag::goihw);
    const memory::desc any_w(wdims, dt::f32, tag::any);
    const memory::desc bias_md({c.cout}, dt::f32, tag::a);
    dnnl::primitive_attr attr;
    attr.set_post_ops(activation_post_ops(c.activation, c.hard_scale));
    const dnnl::convolution_forward::desc d(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct, src.get_desc(), any_w,
        c.bias.empty() ? memory::desc() : bias_md, dst.get_desc(), {c.window.sh, c.window.sw},
        {r.pad_top, r.pad_left}, {r.pad_bottom, r.pad_right});
    const dnnl::convolution_forward::primitive_desc pd(d, attr, eng);
    const memory weights = context_->shared->impl().reordered(c, user_w, pd.weights_desc(), context_->stream);
    std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_WEIGHTS, weights}, {DNNL_ARG_DST, dst}};
    if (!c.bias.empty()) {
      memory bias(bias_md, eng, const_cast<float*>(c.bias.data()));
      args[DNNL_ARG_BIAS] = bias;
    }
    dnnl::convolution_forward prim(pd);
    p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
  };
  auto add_eltwise = [&](dnnl::algorithm alg, float alpha, float beta, const memory& src, const memory& dst) {
    const dnnl::eltwise_forward::desc d(dnnl::prop_kind::forward_inference, alg, src.get_desc(), alpha, beta);
    dnnl::eltwise_forward prim(dnnl::eltwise_forward::primitive_desc(d, eng));
    std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_DST, dst}};
    p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
  };
  auto add_binary = [&](dnnl::algorithm alg, const memory& a, const memory& b, const memory& dst) {
    const dnnl::binary::desc d(alg, a.get_desc(), b.get_desc(), dst.get_desc());
    dnnl::binary prim(dnnl::binary::primitive_desc(d, eng));
    std::unordered_map<int, memory> args = {{DNNL_ARG_SRC_0, a}, {DNNL_ARG_SRC_1, b}, {DNNL_ARG_DST, dst}};
    p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
  };
  // Our own kernel (channel_means.hpp says why). The memories are read at
  // run time, as each forward sets the input's data handle, after the
  // stream's earlier primitives are done.
  auto add_mean = [&](const memory& src, const memory& dst, const Shape& in_shape) {
    const int images = in_shape.n, cells = in_shape.h * in_shape.w, channels = in_shape.c;
    p.steps.push_back([src, dst, images, cells, channels](dnnl::stream& s) {
      s.wait();
      channel_means_nhwc(static_cast<const float*>(src.get_data_handle()), static_cast<float*>(dst.get_data_handle()),
                         images, cells, channels);
    });
  };

  for (int id : order) {
    const Node& n = graph_.node(id);
    if (n.kind == OpKind::kInput) continue;
    const memory& dst = p.node_memory[id];
    const memory& src = p.node_memory[n.inputs[0]];
    const Shape& in_shape = p.shapes[n.inputs[0]];
    switch (n.kind) {
      case OpKind::kConv:
        add_conv(n.conv, src, dst, in_shape, n.name);
        break;
      case OpKind::kActivation: {
        // The same chain as a fused activation, as standalone eltwise steps.
        const dnnl::post_ops po = activation_post_ops(n.activation, n.hard_scale);
        if (po.len() == 0) add_eltwise(dnnl::algorithm::eltwise_linear, 1.f, 0.f, src, dst);
        for (int i = 0; i < po.len(); ++i) {
          float scale, alpha, beta;
          dnnl::algorithm alg;
          po.get_params_eltwise(i, scale, alg, alpha, beta);
          add_eltwise(alg, alpha, beta, i == 0 ? src : dst, dst);
        }
        break;
      }
      case OpKind::kAffine:
        add_eltwise(dnnl::algorithm::eltwise_linear, n.scale, n.shift, src, dst);
        break;
      case OpKind::kLrn: {
        // oneDNN divides alpha by the window size; MatConvNet does not.
        const dnnl::lrn_forward::desc d(dnnl::prop_kind::forward_inference, dnnl::algorithm::lrn_across_channels,
                                        src.get_desc(), n.lrn.size, n.lrn.alpha * n.lrn.size, n.lrn.beta, n.lrn.k);
        dnnl::lrn_forward prim(dnnl::lrn_forward::primitive_desc(d, eng));
        std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_DST, dst}};
        p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
        break;
      }
      case OpKind::kMaxPool:
      case OpKind::kAvgPool: {
        const auto r = resolve(n.window, in_shape.h, in_shape.w, n.name);
        const auto alg = n.kind == OpKind::kMaxPool ? dnnl::algorithm::pooling_max
                                                    : dnnl::algorithm::pooling_avg_exclude_padding;
        const dnnl::pooling_forward::desc d(dnnl::prop_kind::forward_inference, alg, src.get_desc(), dst.get_desc(),
                                            {n.window.sh, n.window.sw}, {n.window.kh, n.window.kw},
                                            {r.pad_top, r.pad_left}, {r.pad_bottom, r.pad_right});
        dnnl::pooling_forward prim(dnnl::pooling_forward::primitive_desc(d, eng));
        std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_DST, dst}};
        p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
        break;
      }
      case OpKind::kGlobalAvgPool:
        add_mean(src, dst, in_shape);
        break;
      case OpKind::kAdd:
        add_binary(dnnl::algorithm::binary_add, src, p.node_memory[n.inputs[1]], dst);
        break;
      case OpKind::kMul:
        add_binary(dnnl::algorithm::binary_mul, src, p.node_memory[n.inputs[1]], dst);
        break;
      case OpKind::kSoftmax: {
        const dnnl::softmax_forward::desc d(dnnl::prop_kind::forward_inference, src.get_desc(), 1);
        dnnl::softmax_forward prim(dnnl::softmax_forward::primitive_desc(d, eng));
        std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src}, {DNNL_ARG_DST, dst}};
        p.steps.push_back([prim, args](dnnl::stream& s) { prim.execute(s, args); });
        break;
      }
      case OpKind::kInput:
        break;
    }
  }
  return *plans_.emplace(key, std::move(plan)).first->second;
}

std::vector<Tensor> Engine::forward(const Tensor& input, const std::vector<int>& taps) {
  if (taps.empty()) throw Error("Engine::forward: no output layer requested");
  if (input.data.size() != input.shape.size()) throw Error("Engine::forward: tensor data does not match its shape");
  Plan& p = plan_for(input.shape, taps);
  p.input.set_data_handle(const_cast<float*>(input.data.data()));
  for (auto& step : p.steps) step(context_->stream);
  context_->stream.wait();
  std::vector<Tensor> out;
  for (int t : taps) {
    Tensor y(p.shapes[t]);
    std::memcpy(y.data.data(), p.node_memory[t].get_data_handle(), y.data.size() * sizeof(float));
    out.push_back(std::move(y));
  }
  return out;
}

}  // namespace ilnet::nn
