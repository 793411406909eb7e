#include "graph_backbone.hpp"

#include <cstring>

#include "ilnet/error.hpp"

namespace ilnet::nn {

GraphModel::GraphModel(Key, BackboneInfo info, Graph graph, int tap, InputFormat format)
    : info_(std::move(info)), graph_(std::move(graph)), tap_(tap), format_(format) {
  const Shape probe{1, 224, 224, 3};
  info_.channels = graph_.infer_shapes(probe, tap_)[tap_].c;
  info_.receptive_field = receptive_field(graph_, tap_, probe, false);
}

std::unique_ptr<Backbone> GraphModel::new_backbone() const { return new_graph_backbone(); }

std::unique_ptr<GraphBackbone> GraphModel::new_graph_backbone() const {
  return std::make_unique<GraphBackbone>(shared_from_this());
}

Tensor GraphModel::to_input(const std::vector<cv::Mat>& images) const {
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

GraphBackbone::GraphBackbone(std::shared_ptr<const GraphModel> model)
    : model_(std::move(model)), engine_(model_->graph_, model_->shared_) {}

std::vector<FeatureMap> GraphBackbone::forward(const std::vector<cv::Mat>& images) {
  const Tensor y = engine_.forward(to_input(images), {tap()})[0];
  std::vector<FeatureMap> maps(y.shape.n);
  const std::size_t per = std::size_t(y.shape.h) * y.shape.w * y.shape.c;
  for (int n = 0; n < y.shape.n; ++n) {
    maps[n].height = y.shape.h, maps[n].width = y.shape.w, maps[n].channels = y.shape.c;
    maps[n].data.assign(y.data.begin() + n * per, y.data.begin() + (n + 1) * per);
  }
  return maps;
}

cv::Size GraphBackbone::output_size(cv::Size input) const {
  const Shape s = graph().infer_shapes({1, input.height, input.width, 3}, tap())[tap()];
  return {s.w, s.h};
}

cv::Point2d GraphBackbone::cell_center(int row, int col, cv::Size input) const {
  const Shape in{1, input.height, input.width, 3};
  return {input_position(graph(), tap(), in, col, false), input_position(graph(), tap(), in, row, true)};
}

}  // namespace ilnet::nn
