#pragma once
// After a successful import: the graph must be usable, i.e. shape inference
// over a small input either works or throws ilnet::Error (never divides by
// zero, overflows or reads out of bounds).
#include "ilnet/error.hpp"
#include "nn/graph.hpp"

namespace ilnet::fuzz {

inline void exercise_graph(const nn::Graph& g, const std::vector<int>& outputs) {
  int channels = 3;
  for (const auto& n : g.nodes())
    if (n.kind == nn::OpKind::kInput) channels = n.channels;
  for (int out : outputs)
    for (int size : {1, 37, 64}) {
      try {
        (void)g.infer_shapes({1, size, size, channels}, out);
        (void)nn::conv_flops(g, out, {1, size, size, channels});
        (void)nn::receptive_field(g, out, {1, size, size, channels}, true);
      } catch (const Error&) {
      }
    }
}

}  // namespace ilnet::fuzz
