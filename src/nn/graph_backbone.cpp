#include "graph_backbone.hpp"

#include <cstring>

#include "ilnet/error.hpp"

namespace ilnet::nn {

GraphBackbone::GraphBackbone(BackboneInfo info, Graph graph, int tap16, int tap8, InputFormat format)
    : info_(std::move(info)), graph_(std::move(graph)), tap16_(tap16), tap8_(tap8), format_(format) {
  engine_ = std::make_unique<Engine>(graph_);
  const Shape probe{1, 224, 224, 3};
  info_.channels = graph_.infer_shapes(probe, tap16_)[tap16_].c;
  info_.stride8_channels = tap8_ >= 0 ? graph_.infer_shapes(probe, tap8_)[tap8_].c : 0;
  info_.receptive_field = receptive_field(graph_, tap16_, probe, false);
}

int GraphBackbone::tap(bool stride8) const {
  if (stride8 && tap8_ < 0) throw Error("backbone " + info_.name + " has no stride-8 tap");
  return stride8 ? tap8_ : tap16_;
}

Tensor GraphBackbone::to_input(const std::vector<cv::Mat>& images) const {
  if (images.empty()) throw Error("backbone " + info_.name + ": no images to forward");
  const cv::Size size = images[0].size();
  Tensor x({int(images.size()), size.height, size.width, 3});
  float* out = x.data.data();
  for (const auto& img : images) {
    if (img.type() != CV_8UC3 || img.size() != size)
      throw Error("backbone " + info_.name + ": a batch needs 8-bit BGR images of one size");
    for (int y = 0; y < size.height; ++y) {
      const unsigned char* row = img.ptr<unsigned char>(y);
      for (int xx = 0; xx < size.width; ++xx, row += 3, out += 3) {
        for (int c = 0; c < 3; ++c) out[c] = (float(row[format_.rgb ? 2 - c : c]) - format_.mean) * format_.scale;
      }
    }
  }
  return x;
}

std::vector<FeatureMap> GraphBackbone::forward(const std::vector<cv::Mat>& images, bool stride8) {
  const Tensor y = engine_->forward(to_input(images), {tap(stride8)})[0];
  std::vector<FeatureMap> maps(y.shape.n);
  const std::size_t per = std::size_t(y.shape.h) * y.shape.w * y.shape.c;
  for (int n = 0; n < y.shape.n; ++n) {
    maps[n].height = y.shape.h, maps[n].width = y.shape.w, maps[n].channels = y.shape.c;
    maps[n].data.assign(y.data.begin() + n * per, y.data.begin() + (n + 1) * per);
  }
  return maps;
}

cv::Size GraphBackbone::output_size(cv::Size input, bool stride8) const {
  const int t = tap(stride8);
  const Shape s = graph_.infer_shapes({1, input.height, input.width, 3}, t)[t];
  return {s.w, s.h};
}

cv::Point2d GraphBackbone::cell_center(int row, int col, cv::Size input, bool stride8) const {
  const Shape in{1, input.height, input.width, 3};
  const int t = tap(stride8);
  return {input_position(graph_, t, in, col, false), input_position(graph_, t, in, row, true)};
}

}  // namespace ilnet::nn
