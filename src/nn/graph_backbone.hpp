#pragma once
// A Model made of a Graph, its output tap(s) and its input normalisation, and
// the Backbones that run it.
#include <algorithm>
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

class GraphBackbone;

class GraphModel : public Model, public std::enable_shared_from_this<GraphModel> {
  struct Key {};  // only create() constructs one: its backbones hold it through shared_from_this()

 public:
  // Requires: tap is a node of `graph`.
  static std::shared_ptr<GraphModel> create(BackboneInfo info, Graph graph, int tap, InputFormat format) {
    return create(std::move(info), std::move(graph), std::vector<int>{tap}, format);
  }
  // Several taps: their maps concatenated along channels, in this order.
  // Requires: every tap is a node of `graph`, and all have the first one's
  // cells (the same output size and cell centres; checked at two input
  // sizes, throwing ilnet::Error, and forward() throws where the sizes
  // differ after all).
  static std::shared_ptr<GraphModel> create(BackboneInfo info, Graph graph, std::vector<int> taps,
                                            InputFormat format) {
    return std::make_shared<GraphModel>(Key{}, std::move(info), std::move(graph), std::move(taps), format);
  }
  GraphModel(Key, BackboneInfo info, Graph graph, std::vector<int> taps, InputFormat format);
  // The weight cache belongs to this graph (its convolutions' addresses).
  GraphModel(const GraphModel&) = delete;
  GraphModel& operator=(const GraphModel&) = delete;

  const BackboneInfo& info() const override { return info_; }
  std::unique_ptr<Backbone> new_backbone() const override;
  std::unique_ptr<GraphBackbone> new_graph_backbone() const;

  const Graph& graph() const { return graph_; }
  // The tap computed last (the highest node id: nodes are in execution order).
  int tap() const { return *std::max_element(taps_.begin(), taps_.end()); }
  const std::vector<int>& taps() const { return taps_; }
  // The network input tensor for a batch of images (what forward() feeds).
  Tensor to_input(const std::vector<cv::Mat>& images) const;

 private:
  BackboneInfo info_;
  Graph graph_;
  std::vector<int> taps_;
  InputFormat format_;
  std::shared_ptr<EngineShared> shared_ = std::make_shared<EngineShared>();
  friend class GraphBackbone;
};

class GraphBackbone : public Backbone {
 public:
  explicit GraphBackbone(std::shared_ptr<const GraphModel> model);
  // The engine refers to the model's graph and holds its plans.
  GraphBackbone(const GraphBackbone&) = delete;
  GraphBackbone& operator=(const GraphBackbone&) = delete;

  const BackboneInfo& info() const override { return model_->info(); }
  std::vector<FeatureMap> forward(const std::vector<cv::Mat>& images) override;
  cv::Size output_size(cv::Size input) const override;
  cv::Point2d cell_center(int row, int col, cv::Size input) const override;

  const GraphModel& model() const { return *model_; }
  const Graph& graph() const { return model_->graph(); }
  int tap() const { return model_->tap(); }
  const std::vector<int>& taps() const { return model_->taps(); }
  Tensor to_input(const std::vector<cv::Mat>& images) const { return model_->to_input(images); }

 private:
  std::shared_ptr<const GraphModel> model_;
  Engine engine_;
};

}  // namespace ilnet::nn
