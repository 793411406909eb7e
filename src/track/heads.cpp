#include "heads.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>

#include <omp.h>
#include <oneapi/dnnl/dnnl.hpp>

#include "ilnet/error.hpp"
#include "util/cpu_dispatch.hpp"

namespace ilnet::track {

namespace {

using dnnl::memory;
using DataType = memory::data_type;

std::uint16_t to_bf16(float f) {  // round to nearest even; inputs are finite
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  u += 0x7fffu + ((u >> 16) & 1u);
  return std::uint16_t(u >> 16);
}

ILNET_CPU_DISPATCH void convert_to_bf16(const float* x, std::size_t n, std::uint16_t* y) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) y[i] = to_bf16(x[i]);
}

// Inverted dropout with p = 0.5 on 64 units: unit j kept (x2) when bit j of
// `bits` is set, else zeroed.
ILNET_CPU_DISPATCH void drop_units(float* h, std::size_t n, std::uint64_t bits) {
  for (std::size_t j = 0; j < n; ++j) h[j] *= ((bits >> j) & 1u) ? 2.f : 0.f;
}

// dh = h > 0 ? dh * gain : 0 (the ReLU's, and dropout's, backward pass).
ILNET_CPU_DISPATCH void relu_backward(float* dh, const float* h, std::size_t n, float gain) {
  for (std::size_t i = 0; i < n; ++i) dh[i] = h[i] > 0 ? dh[i] * gain : 0.f;
}

// sum[o] += dy[i * out + o] over the n rows (a layer's bias gradient).
ILNET_CPU_DISPATCH void add_rows(const float* dy, int n, int out, float* sum) {
  for (int i = 0; i < n; ++i)
    for (int o = 0; o < out; ++o) sum[o] += dy[std::size_t(i) * out + o];
}

// SGD with momentum and weight decay on w[0..count), as MDNet's.
ILNET_CPU_DISPATCH void sgd_update(float* w, float* v, const float* g, long count, float momentum, float clip,
                                   float decay, float lr) {
#pragma omp simd
  for (long i = 0; i < count; ++i) {
    v[i] = momentum * v[i] + g[i] * clip + decay * w[i];
    w[i] -= lr * v[i];
  }
}

double sum_of_squares(const std::vector<float>& v) {
  const float* p = v.data();
  const long n = long(v.size());
  double s = 0;
#pragma omp parallel for simd reduction(+ : s) schedule(static) if (n > 65536)
  for (long i = 0; i < n; ++i) s += double(p[i]) * p[i];
  return s;
}

}  // namespace

// C (m x n, row-major) = op(A) op(B) [+ bias] [ReLU]; op(A) is A (m x k,
// row-major) or, with `at`, the transpose of a k x m row-major array; the
// same for B (k x n, or n x k with `bt`). Primitives are cached per shape.
struct Mlp::Kernels {
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  // (m, n, k, at, bt, bias, relu, in, out types, OpenMP team size: oneDNN
  // sizes a primitive's work split for the team it is created under)
  using Key = std::tuple<int, int, int, bool, bool, bool, bool, DataType, DataType, int>;
  std::map<Key, std::pair<dnnl::matmul, dnnl::matmul::primitive_desc>> cache;

  static dnnl::matmul::primitive_desc describe(const dnnl::engine& engine, const Key& key) {
    const auto [m, n, k, at, bt, bias, relu, in_type, out_type, team] = key;
    (void)team;
    using tag = memory::format_tag;
    const memory::desc a({m, k}, in_type, at ? tag::ba : tag::ab);
    const memory::desc b({k, n}, in_type, bt ? tag::ba : tag::ab);
    const memory::desc c({m, n}, out_type, tag::ab);
    dnnl::primitive_attr attr;
    if (relu) {
      dnnl::post_ops ops;
      ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
      attr.set_post_ops(ops);
    }
    if (bias) return {dnnl::matmul::desc(a, b, memory::desc({1, n}, DataType::f32, tag::ab), c), attr, engine};
    return {dnnl::matmul::desc(a, b, c), attr, engine};
  }

  void run(int m, int n, int k, const void* a, bool at, const void* b, bool bt, const float* bias, bool relu,
           DataType in_type, DataType out_type, void* c) {
    const Key key{m, n, k, at, bt, bias != nullptr, relu, in_type, out_type, omp_get_max_threads()};
    auto it = cache.find(key);
    if (it == cache.end()) {
      if (cache.size() > 256) cache.clear();  // batch sizes vary with the frame; bound the cache
      auto pd = describe(engine, key);
      it = cache.emplace(key, std::make_pair(dnnl::matmul(pd), pd)).first;
    }
    const auto& pd = it->second.second;
    auto wrap = [&](const memory::desc& d, const void* p) { return memory(d, engine, const_cast<void*>(p)); };
    std::unordered_map<int, memory> args{{DNNL_ARG_SRC, wrap(pd.src_desc(), a)},
                                         {DNNL_ARG_WEIGHTS, wrap(pd.weights_desc(), b)},
                                         {DNNL_ARG_DST, wrap(pd.dst_desc(), c)}};
    if (bias) args.emplace(DNNL_ARG_BIAS, wrap(pd.bias_desc(), bias));
    it->second.first.execute(stream, args);
    stream.wait();
  }
};

bool Mlp::bf16_ranking() {
  static const bool native = [] {
    try {
      dnnl::engine engine(dnnl::engine::kind::cpu, 0);
      const auto pd = Kernels::describe(engine, {1024, 512, 512, false, true, true, true, DataType::bf16,
                                                 DataType::bf16, 1});
      // Native kernels only: oneDNN also emulates bfloat16 on plain AVX-512, more slowly than float.
      const std::string impl = pd.impl_info_str();
      return impl.find("avx512_core_bf16") != std::string::npos || impl.find("amx") != std::string::npos;
    } catch (const dnnl::error&) {
      return false;
    }
  }();
  return native;
}

Mlp::Mlp(int inputs, int classes, std::uint64_t seed, int hidden) : kernels_(std::make_unique<Kernels>()) {
  if (inputs < 1 || classes < 1 || hidden < 1) throw Error("Mlp: sizes must be positive");
  const int sizes[4] = {inputs, hidden, hidden, classes};
  for (int l = 0; l < 3; ++l) {
    Layer& L = layers_[l];
    L.in = sizes[l], L.out = sizes[l + 1];
    L.w.resize(std::size_t(L.in) * L.out);
    L.b.resize(L.out);
    L.vw.resize(L.w.size());
    L.vb.resize(L.out);
  }
  reset(seed);
}

void Mlp::reset(std::uint64_t seed) {
  weights_changed();
  const bool cached = initial_.seed == seed && !initial_.w[0].empty();
  if (cached) rng_ = initial_.rng;
  else rng_.seed(seed);
  for (int l = 0; l < 3; ++l) {
    Layer& L = layers_[l];
    std::fill(L.b.begin(), L.b.end(), 0.f);
    std::fill(L.vw.begin(), L.vw.end(), 0.f);
    std::fill(L.vb.begin(), L.vb.end(), 0.f);
    if (cached) {
      std::copy(initial_.w[l].begin(), initial_.w[l].end(), L.w.begin());
      continue;
    }
    std::normal_distribution<float> d(0.f, l < 2 ? std::sqrt(2.f / L.in) : 0.01f);
    for (float& v : L.w) v = d(rng_);
  }
  if (cached) return;
  initial_.seed = seed;
  initial_.rng = rng_;
  for (int l = 0; l < 3; ++l) initial_.w[l] = layers_[l].w;
}

Mlp::~Mlp() = default;

void Mlp::affine(int layer, const void* x, int n, bool relu, bool bf16_in, bool bf16_out, void* y) const {
  const Layer& L = layers_[layer];
  const void* w = bf16_in ? static_cast<const void*>(w16_[layer].data()) : L.w.data();
  kernels_->run(n, L.out, L.in, x, false, w, true, L.b.data(), relu, bf16_in ? DataType::bf16 : DataType::f32,
                bf16_out ? DataType::bf16 : DataType::f32, y);
}

void Mlp::logits(const float* x, int n, float* out) const {
  if (n <= 0) return;
  h1_.resize(std::size_t(n) * layers_[0].out), h2_.resize(std::size_t(n) * layers_[1].out);
  affine(0, x, n, true, false, false, h1_.data());
  affine(1, h1_.data(), n, true, false, false, h2_.data());
  affine(2, h2_.data(), n, false, false, false, out);
}

std::vector<float> Mlp::probability(const float* x, int n, int k) const {
  const int K = classes();
  z_.resize(std::size_t(std::max(n, 0)) * K);
  std::vector<float> p(std::max(n, 0));
  logits(x, n, z_.data());
  for (int i = 0; i < n; ++i) {
    const float* zi = &z_[std::size_t(i) * K];
    const float m = *std::max_element(zi, zi + K);
    double sum = 0;
    for (int c = 0; c < K; ++c) sum += std::exp(double(zi[c] - m));
    p[i] = float(std::exp(double(zi[k] - m)) / sum);
  }
  return p;
}

namespace {

std::vector<float> margins_of(const std::vector<float>& z, int n, int K, int k) {
  std::vector<float> m(std::max(n, 0));
  for (int i = 0; i < n; ++i) {
    float other = -1e30f;
    for (int c = 0; c < K; ++c)
      if (c != k) other = std::max(other, z[std::size_t(i) * K + c]);
    m[i] = z[std::size_t(i) * K + k] - other;
  }
  return m;
}

}  // namespace

std::vector<float> Mlp::margin(const float* x, int n, int k) const {
  z_.resize(std::size_t(std::max(n, 0)) * classes());
  logits(x, n, z_.data());
  return margins_of(z_, n, classes(), k);
}

void Mlp::prepare_ranking(const float* const* rows, int n, RankingRows& out) const {
  const int in = inputs();
  n = std::max(n, 0);
  out.count = n;
  const bool bf16 = bf16_ranking();
  if (bf16) out.bf16.resize(std::size_t(n) * in), out.f32.clear();
  else out.f32.resize(std::size_t(n) * in), out.bf16.clear();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (bf16) convert_to_bf16(rows[i], in, out.bf16.data() + std::size_t(i) * in);
    else std::copy(rows[i], rows[i] + in, out.f32.data() + std::size_t(i) * in);
  }
}

std::vector<float> Mlp::ranking_margin(const float* const* rows, int n, int k) const {
  prepare_ranking(rows, n, ranking_scratch_);
  return ranking_margin(ranking_scratch_, 0, ranking_scratch_.count, k);
}

std::vector<float> Mlp::ranking_margin(const RankingRows& rows, int first, int n, int k) const {
  if (n <= 0) return {};
  if (first < 0 || first > rows.count || n > rows.count - first) throw Error("Mlp::ranking_margin: rows outside the prepared ones");
  const std::size_t at = std::size_t(first) * inputs();
  if (!bf16_ranking()) return margin(rows.f32.data() + at, n, k);
  convert_weights(2);
  h16_.resize(std::size_t(n) * layers_[0].out);
  h2_.resize(std::size_t(n) * layers_[1].out);
  z_.resize(std::size_t(n) * classes());
  affine(0, rows.bf16.data() + at, n, true, true, true, h16_.data());
  affine(1, h16_.data(), n, true, true, false, h2_.data());
  affine(2, h2_.data(), n, false, false, false, z_.data());
  return margins_of(z_, n, classes(), k);
}

void Mlp::convert_weights(int layers) const {
  for (int l = 0; l < layers; ++l) w16_[l].resize(layers_[l].w.size());
#pragma omp parallel
  for (int l = 0; l < layers; ++l) {
    if (w16_current_[l]) continue;
    const int out = layers_[l].out, cols = layers_[l].in;
#pragma omp for schedule(static) nowait
    for (int r = 0; r < out; ++r)
      convert_to_bf16(layers_[l].w.data() + std::size_t(r) * cols, cols, w16_[l].data() + std::size_t(r) * cols);
  }
  for (int l = 0; l < layers; ++l) w16_current_[l] = true;
}

std::vector<std::vector<float>*> Mlp::parameters() {
  weights_changed();  // the caller may change them
  std::vector<std::vector<float>*> out;
  for (auto& L : layers_) out.push_back(&L.w), out.push_back(&L.b);
  return out;
}

float Mlp::forward_backward(const float* x, const int* labels, int n, std::mt19937_64* dropout_rng,
                            std::vector<std::vector<float>>* grads, bool bf16) const {
  const Layer &L0 = layers_[0], &L1 = layers_[1], &L2 = layers_[2];
  std::vector<float>&h1 = h1_, &h2 = h2_, &z = z_;
  h1.resize(std::size_t(n) * L0.out), h2.resize(std::size_t(n) * L1.out), z.resize(std::size_t(n) * L2.out);
  // Inverted dropout with p = 0.5: each unit kept (x2) or zeroed by one fair
  // coin, a bit of the seeded generator.
  auto drop = [&](std::vector<float>& h) {
    if (!dropout_rng) return;
    const std::size_t blocks = h.size() / 64;
    for (std::size_t b = 0; b <= blocks; ++b) {
      const std::uint64_t bits = (*dropout_rng)();
      drop_units(h.data() + b * 64, std::min<std::size_t>(64, h.size() - b * 64), bits);
    }
  };
  if (bf16) {
    convert_weights(1);
    x16_.resize(std::size_t(n) * L0.in);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i)
      convert_to_bf16(x + std::size_t(i) * L0.in, L0.in, x16_.data() + std::size_t(i) * L0.in);
    affine(0, x16_.data(), n, true, true, false, h1.data());
  } else {
    affine(0, x, n, true, false, false, h1.data());
  }
  drop(h1);
  affine(1, h1.data(), n, true, false, false, h2.data());
  drop(h2);
  affine(2, h2.data(), n, false, false, false, z.data());

  const int K = L2.out;
  double loss = 0;
  std::vector<float>& dz = dz_;
  dz.resize(z.size());
  for (int i = 0; i < n; ++i) {
    float* zi = &z[std::size_t(i) * K];
    const float m = *std::max_element(zi, zi + K);
    double sum = 0;
    for (int c = 0; c < K; ++c) sum += std::exp(double(zi[c] - m));
    for (int c = 0; c < K; ++c) {
      const double p = std::exp(double(zi[c] - m)) / sum;
      const double g = p - (c == labels[i] ? 1.0 : 0.0);
      // Saturated samples give vanishing gradients; flushing them keeps
      // denormals (100x slower arithmetic) out of the backward pass.
      dz[std::size_t(i) * K + c] = std::abs(g) < 1e-12 ? 0.f : float(g);
    }
    loss += -(double(zi[labels[i]] - m) - std::log(sum));
  }
  if (!grads) return float(loss);

  grads->resize(6);
  auto& g = *grads;
  // dW = dY^T X, from dy_in and input in `type` (dY itself, or its
  // bfloat16 copy), and the bias gradient from dY.
  auto layer_grads = [&](const Layer& L, const void* input, const std::vector<float>& dy, const void* dy_in,
                         DataType type, int gi) {
    g[gi].resize(L.w.size());
    kernels_->run(L.out, L.in, n, dy_in, true, input, false, nullptr, false, type, DataType::f32, g[gi].data());
    g[gi + 1].assign(L.out, 0.f);
    add_rows(dy.data(), n, L.out, g[gi + 1].data());
  };
  auto float_grads = [&](const Layer& L, const float* input, const std::vector<float>& dy, int gi) {
    layer_grads(L, input, dy, dy.data(), DataType::f32, gi);
  };
  // dX = dY W through the ReLU (and dropout: a kept unit passes 2x, a dropped
  // one is 0 after dropout, so h > 0 tells both).
  const float keep_gain = dropout_rng ? 2.f : 1.f;
  auto back = [&](const Layer& L, const std::vector<float>& dy, const std::vector<float>& h, std::vector<float>& dh) {
    dh.resize(h.size());
    kernels_->run(n, L.in, L.out, dy.data(), false, L.w.data(), false, nullptr, false, DataType::f32, DataType::f32,
                  dh.data());
    relu_backward(dh.data(), h.data(), dh.size(), keep_gain);
  };
  float_grads(L2, h2.data(), dz, 4);
  back(L2, dz, h2, dh2_);
  float_grads(L1, h1.data(), dh2_, 2);
  back(L1, dh2_, h1, dh1_);
  if (bf16) {
    dh16_.resize(dh1_.size());
    convert_to_bf16(dh1_.data(), dh1_.size(), dh16_.data());
    layer_grads(L0, x16_.data(), dh1_, dh16_.data(), DataType::bf16, 0);
  } else {
    float_grads(L0, x, dh1_, 0);
  }
  return float(loss);
}

float Mlp::loss_and_gradient(const float* x, const int* labels, int n, std::vector<std::vector<float>>& grads) const {
  return forward_backward(x, labels, n, nullptr, &grads);
}

float Mlp::train_step(const float* x, const int* labels, int n, const SgdParams& p) {
  std::vector<std::vector<float>>& g = grads_;
  const float loss = forward_backward(x, labels, n, &rng_, &g, bf16_training());
  weights_changed();  // below
  double norm2 = 0;
  for (const auto& v : g) norm2 += sum_of_squares(v);
  const float clip = (p.gradient_clip > 0 && norm2 > double(p.gradient_clip) * p.gradient_clip)
                         ? float(p.gradient_clip / std::sqrt(norm2))
                         : 1.f;
  for (int l = 0; l < 3; ++l) {
    Layer& L = layers_[l];
    const float lr = p.learning_rate * (l == 2 ? p.last_layer_multiplier : 1.f);
    auto step = [&](std::vector<float>& w, std::vector<float>& v, const std::vector<float>& grad) {
      const long count = long(w.size());
      // Each thread updates one contiguous part (the same arithmetic as one pass).
#pragma omp parallel if (count > 65536)
      {
        const long parts = omp_get_num_threads(), part = omp_get_thread_num();
        const long begin = count * part / parts, end = count * (part + 1) / parts;
        sgd_update(w.data() + begin, v.data() + begin, grad.data() + begin, end - begin, p.momentum, clip,
                   p.weight_decay, lr);
      }
    };
    step(L.w, L.vw, g[2 * l]);
    step(L.b, L.vb, g[2 * l + 1]);
  }
  return loss;
}

}  // namespace ilnet::track
