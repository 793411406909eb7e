#pragma once
// An independent reference for the TFLite import: runs a uint8-quantised
// TFLite model the way TFLite's reference kernels do, in integers, on the
// model's own tensors and layouts (OHWI filters, 1HWC depthwise filters, NHWC
// activations), with none of the importer's conversions or the engine.
#include <cmath>
#include <fstream>
#include <map>

#include "nn/flatbuffer.hpp"

namespace ilnet::test {

class QuantizedTflite {
 public:
  explicit QuantizedTflite(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    fb_ = std::make_unique<nn::FlatBuffer>(
        std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), file);
    const auto model = fb_->root();
    for (const auto& oc : model.tables(1)) codes_.push_back(std::max<int>(oc.scalar<std::int8_t>(0), oc.scalar<std::int32_t>(3)));
    buffers_ = model.tables(4);
    graph_ = std::make_unique<nn::FlatBuffer::Table>(model.tables(2).at(0));
    for (const auto& t : graph_->tables(0)) {
      T info;
      info.shape = t.scalars<std::int32_t>(0);
      info.buffer = t.scalar<std::uint32_t>(2);
      info.name = t.string(3);
      info.scale = 1.f, info.zero = 0;
      if (t.has(4)) {
        const auto scale = t.table(4).scalars<float>(2);
        const auto zero = t.table(4).scalars<std::int64_t>(3);
        if (!scale.empty()) info.scale = scale[0];
        if (!zero.empty()) info.zero = int(zero[0]);
      }
      tensors_.push_back(info);
    }
  }

  // Runs on uint8 input values (NHWC, the input tensor's shape) and returns
  // the dequantised values of the last operator's output.
  std::vector<float> run(const std::vector<int>& input) {
    int last = -1;
    const std::vector<int> q = run_quantised(input, last);
    std::vector<float> real;
    for (int v : q) real.push_back(tensors_[last].scale * (v - tensors_[last].zero));
    return real;
  }

  // The same, the last output's raw uint8 values (its tensor index in `last`).
  std::vector<int> run_quantised(const std::vector<int>& input, int& last) {
    std::map<int, std::vector<int>> value;
    value[graph_->scalars<std::int32_t>(1).at(0)] = input;
    last = -1;
    for (const auto& op : graph_->tables(3)) {
      const int code = codes_.at(op.scalar<std::uint32_t>(0));
      const auto ins = op.scalars<std::int32_t>(1);
      const int out = op.scalars<std::int32_t>(2).at(0);
      const auto& x = value.at(ins[0]);
      if (code == 3 || code == 4) value[out] = conv(op, code == 4, ins, out, x);
      else if (code == 1) value[out] = avg_pool(op, ins[0], out, x);
      else if (code == 22 || code == 25) value[out] = x;  // reshape; softmax is monotone, compare logits
      else throw std::runtime_error("reference: unsupported op " + std::to_string(code));
      last = out;
    }
    return value.at(last);
  }

 private:
  struct T {
    std::vector<int> shape;
    std::uint32_t buffer;
    std::string name;
    float scale;
    int zero;
  };

  std::vector<int> data(int tensor) const {
    const auto [n, first] = buffers_.at(tensors_[tensor].buffer).vector(0);
    const std::uint8_t* p = fb_->data(first, n);
    std::vector<int> out;
    if (tensors_[tensor].shape.size() == 1) {  // int32 bias
      for (std::size_t i = 0; i < n / 4; ++i) {
        std::int32_t v;
        std::memcpy(&v, p + 4 * i, 4);
        out.push_back(v);
      }
    } else {
      out.assign(p, p + n);
    }
    return out;
  }

  static int same_offset(int in, int out, int k, int s) { return std::max((out - 1) * s + k - in, 0) / 2; }

  int requantize(double acc, double multiplier, int zero, int lo, int hi) const {
    return std::min(hi, std::max(lo, int(std::lround(acc * multiplier)) + zero));
  }

  std::vector<int> conv(const nn::FlatBuffer::Table& op, bool depthwise, const std::vector<int>& ins, int out,
                        const std::vector<int>& x) const {
    const T &ti = tensors_[ins[0]], &tw = tensors_[ins[1]], &to = tensors_[out];
    const auto w = data(ins[1]);
    const auto b = data(ins[2]);
    const auto o = op.table(4);
    const bool same = o.scalar<std::int8_t>(0) == 0;
    const int sw = o.scalar<std::int32_t>(1, 1), sh = o.scalar<std::int32_t>(2, 1);
    const int act = o.scalar<std::int8_t>(depthwise ? 4 : 3);
    const int H = ti.shape[1], W = ti.shape[2], C = ti.shape[3];
    const int OH = to.shape[1], OW = to.shape[2], OC = to.shape[3];
    const int KH = tw.shape[1], KW = tw.shape[2];
    const int pt = same ? same_offset(H, OH, KH, sh) : 0, pl = same ? same_offset(W, OW, KW, sw) : 0;
    const double m = double(ti.scale) * tw.scale / to.scale;
    const int lo = act == 0 ? 0 : to.zero;
    const int hi = act == 3 ? std::min(255, to.zero + int(std::lround(6.0 / to.scale))) : 255;
    std::vector<int> y(std::size_t(OH) * OW * OC);
    for (int oy = 0; oy < OH; ++oy)
      for (int ox = 0; ox < OW; ++ox)
        for (int oc = 0; oc < OC; ++oc) {
          long long acc = b[oc];
          for (int ky = 0; ky < KH; ++ky)
            for (int kx = 0; kx < KW; ++kx) {
              const int iy = oy * sh - pt + ky, ix = ox * sw - pl + kx;
              if (iy < 0 || ix < 0 || iy >= H || ix >= W) continue;
              if (depthwise) {
                const int ic = oc / (OC / C);
                acc += (long long)(x[(std::size_t(iy) * W + ix) * C + ic] - ti.zero) *
                       (w[(std::size_t(ky) * KW + kx) * OC + oc] - tw.zero);
              } else {
                for (int ic = 0; ic < C; ++ic)
                  acc += (long long)(x[(std::size_t(iy) * W + ix) * C + ic] - ti.zero) *
                         (w[((std::size_t(oc) * KH + ky) * KW + kx) * C + ic] - tw.zero);
              }
            }
          y[(std::size_t(oy) * OW + ox) * OC + oc] = requantize(double(acc), m, to.zero, lo, hi);
        }
    return y;
  }

  std::vector<int> avg_pool(const nn::FlatBuffer::Table& op, int in, int out, const std::vector<int>& x) const {
    const T &ti = tensors_[in], &to = tensors_[out];
    const auto o = op.table(4);
    const int kw = o.scalar<std::int32_t>(3), kh = o.scalar<std::int32_t>(4);
    const int H = ti.shape[1], W = ti.shape[2], C = ti.shape[3];
    if (kh != H || kw != W) throw std::runtime_error("reference: only global average pooling");
    std::vector<int> y(C);
    for (int c = 0; c < C; ++c) {
      long long sum = 0;
      for (int i = 0; i < H * W; ++i) sum += x[std::size_t(i) * C + c];
      const double real = ti.scale * (double(sum) / (H * W) - ti.zero);
      y[c] = std::min(255, std::max(0, int(std::lround(real / to.scale)) + to.zero));
    }
    return y;
  }

  std::unique_ptr<nn::FlatBuffer> fb_;
  std::unique_ptr<nn::FlatBuffer::Table> graph_;
  std::vector<nn::FlatBuffer::Table> buffers_;
  std::vector<int> codes_;
  std::vector<T> tensors_;
};

}  // namespace ilnet::test
