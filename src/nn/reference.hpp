#pragma once
// Plain, obviously-correct implementations of every layer: the yardstick the
// oneDNN engine is tested against. Slow by design; never used for tracking.
#include "graph.hpp"

namespace ilnet::nn::reference {

float activate(Activation a, float x, float hard_scale = 1.f / 6.f);
Tensor conv(const Tensor& x, const ConvParams& p, const std::string& name = "conv");
Tensor lrn(const Tensor& x, const LrnParams& p);
Tensor max_pool(const Tensor& x, const Window& w);
Tensor avg_pool(const Tensor& x, const Window& w);
Tensor global_avg_pool(const Tensor& x);
Tensor softmax(const Tensor& x);

// Runs the graph up to `last` node by node with the functions above.
Tensor forward(const Graph& g, const Tensor& input, int last);

}  // namespace ilnet::nn::reference
