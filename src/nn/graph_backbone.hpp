#pragma once
// A Backbone made of a Graph, its taps and its input normalisation.
#include <memory>

#include "engine.hpp"
#include "graph.hpp"
#include "ilnet/backbone.hpp"

namespace ilnet::nn {

// Pixel normalisation of a network input: value = (channel - mean) * scale,
// channels in RGB order when `rgb`, else BGR.
struct InputFormat {
  bool rgb = true;
  float mean = 0.f;
  float scale = 1.f;
};

class GraphBackbone : public Backbone {
 public:
  // Requires: tap16 (and tap8 when >= 0) are nodes of `graph`.
  GraphBackbone(BackboneInfo info, Graph graph, int tap16, int tap8, InputFormat format);
  // The engine refers to graph_: a copy or move would leave it pointing at the old one.
  GraphBackbone(const GraphBackbone&) = delete;
  GraphBackbone& operator=(const GraphBackbone&) = delete;

  const BackboneInfo& info() const override { return info_; }
  std::vector<FeatureMap> forward(const std::vector<cv::Mat>& images, bool stride8 = false) override;
  cv::Size output_size(cv::Size input, bool stride8 = false) const override;
  cv::Point2d cell_center(int row, int col, cv::Size input, bool stride8 = false) const override;

  const Graph& graph() const { return graph_; }
  // The graph node of the stride-16 (or stride-8) tap.
  int tap(bool stride8) const;
  // The network input tensor for a batch of images (what forward() feeds).
  Tensor to_input(const std::vector<cv::Mat>& images) const;

 private:
  BackboneInfo info_;
  Graph graph_;
  int tap16_, tap8_;
  InputFormat format_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace ilnet::nn
