#pragma once
// Runs a Graph with oneDNN primitives (CPU, NHWC float32; the global average
// pool by the project's own kernel, channel_means.hpp). Primitives are
// built once per input shape, set of taps and OpenMP team size (oneDNN sizes
// a primitive's work split for the team it is created under) and then
// cached; intermediate buffers are reused as soon as no later layer reads
// them. Engines over one graph may share one EngineShared: the weights each
// convolution's primitive wants reordered are then made once for all.
#include <map>
#include <memory>
#include <vector>

#include "graph.hpp"

namespace ilnet::nn {

// What the engines over one graph share: oneDNN's CPU engine and each
// convolution's weights in the layouts its primitives asked for (made on
// first use, read-only after). Thread-safe.
class EngineShared {
 public:
  EngineShared();
  ~EngineShared();
  EngineShared(const EngineShared&) = delete;
  EngineShared& operator=(const EngineShared&) = delete;
  // Weight tensors reordered so far (one per convolution and layout).
  std::size_t reordered_weights() const;
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class Engine {
 public:
  // Requires: `graph` outlives the engine and is not changed afterwards;
  // `shared`, when given, belongs to engines over this same graph only.
  explicit Engine(const Graph& graph, std::shared_ptr<EngineShared> shared = nullptr);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Runs the graph on `input` (NHWC; its shape, the taps and the calling
  // thread's omp_get_max_threads() pick the cached plan) and returns the
  // outputs of `taps`, NHWC. Throws ilnet::Error on a bad shape.
  std::vector<Tensor> forward(const Tensor& input, const std::vector<int>& taps);

  // Number of cached plans (one per input shape, taps and team size).
  std::size_t plans() const { return plans_.size(); }

 private:
  struct Plan;
  Plan& plan_for(const Shape& input, const std::vector<int>& taps);
  const Graph& graph_;
  struct Context;
  std::unique_ptr<Context> context_;
  std::map<std::pair<std::vector<int>, std::vector<int>>, std::unique_ptr<Plan>> plans_;  // (n, h, w, c, team), taps
};

}  // namespace ilnet::nn
