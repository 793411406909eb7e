#pragma once
// Plain, obviously-correct implementations of every layer: the yardstick the
// oneDNN engine is tested against. Slow by design; never used for tracking.
#include "graph.hpp"
#include "models.hpp"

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

namespace ilnet::nn {

// VGG-M conv1-3 weights drawn from He-normal (seeded), biases 0.1: a network
// of the real geometry for tests and benchmarks without the model file.
VggmWeights random_vggm_weights(unsigned seed);

}  // namespace ilnet::nn
