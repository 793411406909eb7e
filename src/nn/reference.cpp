#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ilnet/error.hpp"

namespace ilnet::nn::reference {

float activate(Activation a, float x, float hard_scale) {
  switch (a) {
    case Activation::kRelu:
      return std::max(x, 0.f);
    case Activation::kRelu6:
      return std::min(std::max(x, 0.f), 6.f);
    case Activation::kHardSwish:
      return x * std::min(std::max(x + 3.f, 0.f), 6.f) * hard_scale;
    case Activation::kHardSigmoid:
      return std::min(std::max(x + 3.f, 0.f), 6.f) * hard_scale;
    case Activation::kNone:
      break;
  }
  return x;
}

Tensor conv(const Tensor& x, const ConvParams& p, const std::string& name) {
  const auto r = resolve(p.window, x.shape.h, x.shape.w, name);
  Tensor y({x.shape.n, r.out_h, r.out_w, p.cout});
  const int cin_g = p.cin / p.groups, cout_g = p.cout / p.groups;
  for (int n = 0; n < x.shape.n; ++n)
    for (int oy = 0; oy < r.out_h; ++oy)
      for (int ox = 0; ox < r.out_w; ++ox)
        for (int oc = 0; oc < p.cout; ++oc) {
          const int g = oc / cout_g;
          double sum = p.bias.empty() ? 0.0 : p.bias[oc];
          for (int ky = 0; ky < p.window.kh; ++ky)
            for (int kx = 0; kx < p.window.kw; ++kx) {
              const int iy = oy * p.window.sh - r.pad_top + ky, ix = ox * p.window.sw - r.pad_left + kx;
              if (iy < 0 || ix < 0 || iy >= x.shape.h || ix >= x.shape.w) continue;
              for (int ic = 0; ic < cin_g; ++ic)
                sum += double(p.weights[((std::size_t(oc) * cin_g + ic) * p.window.kh + ky) * p.window.kw + kx]) *
                       x.at(n, iy, ix, g * cin_g + ic);
            }
          y.at(n, oy, ox, oc) = activate(p.activation, float(sum), p.hard_scale);
        }
  return y;
}

Tensor lrn(const Tensor& x, const LrnParams& p) {
  Tensor y(x.shape);
  const int half = (p.size - 1) / 2;
  for (int n = 0; n < x.shape.n; ++n)
    for (int yy = 0; yy < x.shape.h; ++yy)
      for (int xx = 0; xx < x.shape.w; ++xx)
        for (int c = 0; c < x.shape.c; ++c) {
          double sum = 0;
          for (int k = std::max(0, c - half); k <= std::min(x.shape.c - 1, c + p.size - 1 - half); ++k)
            sum += double(x.at(n, yy, xx, k)) * x.at(n, yy, xx, k);
          y.at(n, yy, xx, c) = float(x.at(n, yy, xx, c) / std::pow(p.k + p.alpha * sum, double(p.beta)));
        }
  return y;
}

template <bool kMax>
static Tensor pool(const Tensor& x, const Window& w) {
  const auto r = resolve(w, x.shape.h, x.shape.w, "pool");
  Tensor y({x.shape.n, r.out_h, r.out_w, x.shape.c});
  for (int n = 0; n < x.shape.n; ++n)
    for (int oy = 0; oy < r.out_h; ++oy)
      for (int ox = 0; ox < r.out_w; ++ox)
        for (int c = 0; c < x.shape.c; ++c) {
          double acc = kMax ? -std::numeric_limits<double>::infinity() : 0.0;
          int count = 0;
          for (int ky = 0; ky < w.kh; ++ky)
            for (int kx = 0; kx < w.kw; ++kx) {
              const int iy = oy * w.sh - r.pad_top + ky, ix = ox * w.sw - r.pad_left + kx;
              if (iy < 0 || ix < 0 || iy >= x.shape.h || ix >= x.shape.w) continue;
              const double v = x.at(n, iy, ix, c);
              acc = kMax ? std::max(acc, v) : acc + v;
              ++count;
            }
          y.at(n, oy, ox, c) = float(kMax ? acc : acc / std::max(count, 1));
        }
  return y;
}

Tensor max_pool(const Tensor& x, const Window& w) { return pool<true>(x, w); }
Tensor avg_pool(const Tensor& x, const Window& w) { return pool<false>(x, w); }

Tensor global_avg_pool(const Tensor& x) {
  Tensor y({x.shape.n, 1, 1, x.shape.c});
  for (int n = 0; n < x.shape.n; ++n)
    for (int c = 0; c < x.shape.c; ++c) {
      double s = 0;
      for (int yy = 0; yy < x.shape.h; ++yy)
        for (int xx = 0; xx < x.shape.w; ++xx) s += x.at(n, yy, xx, c);
      y.at(n, 0, 0, c) = float(s / (x.shape.h * x.shape.w));
    }
  return y;
}

Tensor softmax(const Tensor& x) {
  Tensor y(x.shape);
  const std::size_t cells = x.shape.size() / x.shape.c;
  for (std::size_t i = 0; i < cells; ++i) {
    const float* in = &x.data[i * x.shape.c];
    float* out = &y.data[i * x.shape.c];
    const float m = *std::max_element(in, in + x.shape.c);
    double sum = 0;
    for (int c = 0; c < x.shape.c; ++c) sum += std::exp(double(in[c]) - m);
    for (int c = 0; c < x.shape.c; ++c) out[c] = float(std::exp(double(in[c]) - m) / sum);
  }
  return y;
}

Tensor forward(const Graph& g, const Tensor& input, int last) {
  std::vector<Tensor> out(g.nodes().size());
  g.infer_shapes(input.shape, last);  // validates shapes up front
  for (int id : g.needed(last)) {
    const Node& n = g.node(id);
    auto in = [&](int k) -> const Tensor& { return out[n.inputs[k]]; };
    Tensor y;
    switch (n.kind) {
      case OpKind::kInput:
        y = input;
        break;
      case OpKind::kConv:
        y = conv(in(0), n.conv, n.name);
        break;
      case OpKind::kActivation:
        y = in(0);
        for (float& v : y.data) v = activate(n.activation, v, n.hard_scale);
        break;
      case OpKind::kAffine:
        y = in(0);
        for (float& v : y.data) v = n.scale * v + n.shift;
        break;
      case OpKind::kLrn:
        y = lrn(in(0), n.lrn);
        break;
      case OpKind::kMaxPool:
        y = max_pool(in(0), n.window);
        break;
      case OpKind::kAvgPool:
        y = avg_pool(in(0), n.window);
        break;
      case OpKind::kGlobalAvgPool:
        y = global_avg_pool(in(0));
        break;
      case OpKind::kAdd:
        y = in(0);
        for (std::size_t i = 0; i < y.data.size(); ++i) y.data[i] += in(1).data[i];
        break;
      case OpKind::kMul: {
        y = in(0);
        const int c = y.shape.c;
        const std::size_t per_image = std::size_t(y.shape.h) * y.shape.w * c;
        for (std::size_t i = 0; i < y.data.size(); ++i) y.data[i] *= in(1).data[(i / per_image) * c + i % c];
        break;
      }
      case OpKind::kSoftmax:
        y = softmax(in(0));
        break;
    }
    out[id] = std::move(y);
  }
  return out[last];
}

}  // namespace ilnet::nn::reference
