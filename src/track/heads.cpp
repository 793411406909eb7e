#include "heads.hpp"

#include <algorithm>
#include <cmath>

#include <oneapi/dnnl/dnnl.hpp>

namespace ilnet::track {

namespace {

// Row-major C (m x n) = A (m x k) * op(B) + beta C, with op(B) = B^T when `bt`.
void gemm(bool at, bool bt, int m, int n, int k, const float* a, const float* b, float beta, float* c) {
  dnnl_sgemm(at ? 'T' : 'N', bt ? 'T' : 'N', m, n, k, 1.f, a, at ? m : k, b, bt ? k : n, beta, c, n);
}

void affine(const std::vector<float>& w, const std::vector<float>& b, int in, int out, const float* x, int n, float* y) {
  for (int i = 0; i < n; ++i) std::copy(b.begin(), b.end(), y + std::size_t(i) * out);
  gemm(false, true, n, out, in, x, w.data(), 1.f, y);
}

}  // namespace

Mlp::Mlp(int inputs, int classes, std::uint64_t seed, int hidden) : rng_(seed) {
  const int sizes[4] = {inputs, hidden, hidden, classes};
  for (int l = 0; l < 3; ++l) {
    Layer& L = layers_[l];
    L.in = sizes[l], L.out = sizes[l + 1];
    L.w.resize(std::size_t(L.in) * L.out);
    L.b.assign(L.out, 0.f);
    L.vw.assign(L.w.size(), 0.f);
    L.vb.assign(L.out, 0.f);
    std::normal_distribution<float> d(0.f, l < 2 ? std::sqrt(2.f / L.in) : 0.01f);
    for (float& v : L.w) v = d(rng_);
  }
}

void Mlp::logits(const float* x, int n, float* out) const {
  std::vector<float>&h1 = eval_h1_, &h2 = eval_h2_;
  h1.resize(std::size_t(n) * layers_[0].out), h2.resize(std::size_t(n) * layers_[1].out);
  affine(layers_[0].w, layers_[0].b, layers_[0].in, layers_[0].out, x, n, h1.data());
  for (float& v : h1) v = std::max(v, 0.f);
  affine(layers_[1].w, layers_[1].b, layers_[1].in, layers_[1].out, h1.data(), n, h2.data());
  for (float& v : h2) v = std::max(v, 0.f);
  affine(layers_[2].w, layers_[2].b, layers_[2].in, layers_[2].out, h2.data(), n, out);
}

std::vector<float> Mlp::probability(const float* x, int n, int k) const {
  const int K = classes();
  std::vector<float>& z = eval_z_;
  z.resize(std::size_t(n) * K);
  std::vector<float> p(n);
  logits(x, n, z.data());
  for (int i = 0; i < n; ++i) {
    const float* zi = &z[std::size_t(i) * K];
    const float m = *std::max_element(zi, zi + K);
    double sum = 0;
    for (int c = 0; c < K; ++c) sum += std::exp(double(zi[c] - m));
    p[i] = float(std::exp(double(zi[k] - m)) / sum);
  }
  return p;
}

std::vector<float> Mlp::margin(const float* x, int n, int k) const {
  const int K = classes();
  std::vector<float>& z = eval_z_;
  z.resize(std::size_t(n) * K);
  logits(x, n, z.data());
  std::vector<float> m(n);
  for (int i = 0; i < n; ++i) {
    float other = -1e30f;
    for (int c = 0; c < K; ++c)
      if (c != k) other = std::max(other, z[std::size_t(i) * K + c]);
    m[i] = z[std::size_t(i) * K + k] - other;
  }
  return m;
}

std::vector<std::vector<float>*> Mlp::parameters() {
  std::vector<std::vector<float>*> out;
  for (auto& L : layers_) out.push_back(&L.w), out.push_back(&L.b);
  return out;
}

float Mlp::forward_backward(const float* x, const int* labels, int n, bool dropout,
                            std::vector<std::vector<float>>* grads) {
  const Layer &L0 = layers_[0], &L1 = layers_[1], &L2 = layers_[2];
  std::vector<float>&h1 = h1_, &h2 = h2_, &z = z_;
  h1.resize(std::size_t(n) * L0.out), h2.resize(std::size_t(n) * L1.out), z.resize(std::size_t(n) * L2.out);
  std::vector<float>&m1 = m1_, &m2 = m2_;  // dropout masks (0 or 2: inverted dropout with p = 0.5)
  auto drop = [&](std::vector<float>& h, std::vector<float>& mask) {
    if (!dropout) return;
    mask.resize(h.size());
    std::uint64_t bits = 0;  // one fair coin per bit of the seeded generator
    for (std::size_t i = 0; i < h.size(); ++i) {
      if (i % 64 == 0) bits = rng_();
      h[i] *= (mask[i] = (bits >> (i % 64)) & 1 ? 2.f : 0.f);
    }
  };
  affine(L0.w, L0.b, L0.in, L0.out, x, n, h1.data());
  for (float& v : h1) v = std::max(v, 0.f);
  drop(h1, m1);
  affine(L1.w, L1.b, L1.in, L1.out, h1.data(), n, h2.data());
  for (float& v : h2) v = std::max(v, 0.f);
  drop(h2, m2);
  affine(L2.w, L2.b, L2.in, L2.out, h2.data(), n, z.data());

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
  auto layer_grads = [&](const Layer& L, const float* input, const std::vector<float>& dy, int gi) {
    g[gi].resize(L.w.size());
    gemm(true, false, L.out, L.in, n, dy.data(), input, 0.f, g[gi].data());  // dW = dY^T X
    g[gi + 1].assign(L.out, 0.f);
    for (int i = 0; i < n; ++i)
      for (int o = 0; o < L.out; ++o) g[gi + 1][o] += dy[std::size_t(i) * L.out + o];
  };
  layer_grads(L2, h2.data(), dz, 4);
  std::vector<float>& dh2 = dh2_;
  dh2.resize(h2.size());
  gemm(false, false, n, L2.in, L2.out, dz.data(), L2.w.data(), 0.f, dh2.data());  // dX = dY W
  for (std::size_t i = 0; i < dh2.size(); ++i) dh2[i] = h2[i] > 0 ? dh2[i] * (dropout ? m2[i] : 1.f) : 0.f;
  layer_grads(L1, h1.data(), dh2, 2);
  std::vector<float>& dh1 = dh1_;
  dh1.resize(h1.size());
  gemm(false, false, n, L1.in, L1.out, dh2.data(), L1.w.data(), 0.f, dh1.data());
  for (std::size_t i = 0; i < dh1.size(); ++i) dh1[i] = h1[i] > 0 ? dh1[i] * (dropout ? m1[i] : 1.f) : 0.f;
  layer_grads(L0, x, dh1, 0);
  return float(loss);
}

float Mlp::loss_and_gradient(const float* x, const int* labels, int n, std::vector<std::vector<float>>& grads) const {
  return const_cast<Mlp*>(this)->forward_backward(x, labels, n, false, &grads);
}

float Mlp::train_step(const float* x, const int* labels, int n, const SgdParams& p) {
  std::vector<std::vector<float>>& g = grads_;
  const float loss = forward_backward(x, labels, n, true, &g);
  double norm2 = 0;
  for (const auto& v : g)
    for (float e : v) norm2 += double(e) * e;
  const float clip = (p.gradient_clip > 0 && norm2 > double(p.gradient_clip) * p.gradient_clip)
                         ? float(p.gradient_clip / std::sqrt(norm2))
                         : 1.f;
  for (int l = 0; l < 3; ++l) {
    Layer& L = layers_[l];
    const float lr = p.learning_rate * (l == 2 ? p.last_layer_multiplier : 1.f);
    auto step = [&](std::vector<float>& w, std::vector<float>& v, const std::vector<float>& grad) {
      for (std::size_t i = 0; i < w.size(); ++i) {
        v[i] = p.momentum * v[i] + grad[i] * clip + p.weight_decay * w[i];
        w[i] -= lr * v[i];
      }
    };
    step(L.w, L.vw, g[2 * l]);
    step(L.b, L.vb, g[2 * l + 1]);
  }
  return loss;
}

}  // namespace ilnet::track
