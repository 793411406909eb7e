#include "graph_backbone.hpp"

#include <algorithm>
#include <cstring>

#include "ilnet/error.hpp"

namespace ilnet::nn {

GraphModel::GraphModel(Key, BackboneInfo info, Graph graph, std::vector<int> taps, InputFormat format)
    : info_(std::move(info)), graph_(std::move(graph)), taps_(std::move(taps)), format_(format) {
  if (taps_.empty()) throw Error("backbone " + info_.name + ": no output tap");
  // Taps on the first one's cells: the same map size, first cell and cell
  // step, at two input sizes (SAME padding depends on the size).
  const int first = taps_[0];
  auto same_cells = [&](int tap) {
    for (const Shape in : {Shape{1, 224, 224, 3}, Shape{1, 139, 203, 3}}) {
      const Shape a = graph_.infer_shapes(in, tap)[tap], b = graph_.infer_shapes(in, first)[first];
      if (a.h != b.h || a.w != b.w) return false;
      for (const bool vertical : {false, true})
        for (const double cell : {0.0, 1.0})
          if (input_position(graph_, tap, in, cell, vertical) != input_position(graph_, first, in, cell, vertical))
            return false;
    }
    return true;
  };
  const Shape probe{1, 224, 224, 3};
  info_.channels = 0, info_.receptive_field = 0;
  for (std::size_t t = 0; t < taps_.size(); ++t) {
    const int tap = taps_[t];
    if (t > 0 && !same_cells(tap))
      throw Error("backbone " + info_.name + ": tap '" + graph_.node(tap).name + "' has other cells than '" +
                  graph_.node(first).name + "'");
    info_.channels += graph_.infer_shapes(probe, tap)[tap].c;
    info_.receptive_field = std::max(info_.receptive_field, receptive_field(graph_, tap, probe, false));
  }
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
  const std::vector<Tensor> ys = engine_.forward(to_input(images), taps());
  const Shape& s = ys[0].shape;
  int channels = 0;
  for (const Tensor& y : ys) {
    if (y.shape.n != s.n || y.shape.h != s.h || y.shape.w != s.w)  // load time checked two input sizes only
      throw Error("backbone " + info().name + ": its taps give maps of other sizes for a " +
                  std::to_string(images[0].cols) + "x" + std::to_string(images[0].rows) + " input");
    channels += y.shape.c;
  }
  std::vector<FeatureMap> maps(s.n);
  const std::size_t cells = std::size_t(s.h) * s.w;
  for (int n = 0; n < s.n; ++n) {
    FeatureMap& m = maps[n];
    m.height = s.h, m.width = s.w, m.channels = channels;
    m.data.resize(cells * channels);
    int offset = 0;  // each tap's channels, in tap order, in every cell
    for (const Tensor& y : ys) {
      const int c = y.shape.c;
      const float* from = y.data.data() + n * cells * c;
      for (std::size_t k = 0; k < cells; ++k)
        std::memcpy(&m.data[k * channels + offset], from + k * c, c * sizeof(float));
      offset += c;
    }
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
