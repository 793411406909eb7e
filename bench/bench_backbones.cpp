// Backbone forward passes at the tracker's input sizes, OpenCV DNN on the same
// VGG-M layers, and the machine's sgemm peak (dnnl_sgemm, 1024^3) to put the
// GFLOP/s in context. Run: build/bench/ilnet_bench --benchmark_filter=Backbone
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include <oneapi/dnnl/dnnl.hpp>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "ilnet/backbone.hpp"
#include "nn/models.hpp"
#include "opencv_vggm.hpp"
#include "nn/reference.hpp"

namespace {

using namespace ilnet;

// Backbones by name; VGG-M with seeded random weights when its .mat is absent
// (speed does not depend on the values).
nn::GraphBackbone* backbone(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Backbone>> cache;
  auto& slot = cache[name];
  if (!slot) {
    try {
      slot = load_backbone(name);
    } catch (const std::exception&) {
      if (name == "vggm") slot = nn::make_vggm(nn::random_vggm_weights(1), "random weights")->new_backbone();
    }
  }
  return dynamic_cast<nn::GraphBackbone*>(slot.get());
}

void forward(benchmark::State& state, const std::string& name, int size, int batch) {
  nn::GraphBackbone* net = backbone(name);
  if (!net) {
    state.SkipWithError((name + ": model not available").c_str());
    return;
  }
  std::vector<cv::Mat> images(batch, cv::Mat(size, size, CV_8UC3));
  for (auto& m : images) {
    m = cv::Mat(size, size, CV_8UC3);
    cv::randu(m, 0, 255);
  }
  net->forward(images);  // builds and caches the plan
  for (auto _ : state) benchmark::DoNotOptimize(net->forward(images));
  const double flops = nn::conv_flops(net->graph(), net->tap(), {batch, size, size, 3});
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP"] = flops * 1e-9;
}

void BM_Backbone(benchmark::State& state, std::string name, int size, int batch) { forward(state, name, size, batch); }

#define BACKBONE_BENCHMARKS(NAME)                                                                    \
  BENCHMARK_CAPTURE(BM_Backbone, NAME##_299, std::string(#NAME), 299, 1)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Backbone, NAME##_139, std::string(#NAME), 139, 1)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Backbone, NAME##_107x8, std::string(#NAME), 107, 8)->Unit(benchmark::kMillisecond);
BACKBONE_BENCHMARKS(vggm)
BACKBONE_BENCHMARKS(mobilenetv3)
BACKBONE_BENCHMARKS(mobilenetv2)
BACKBONE_BENCHMARKS(mobilenetv1)

void BM_OpenCvDnnVggm(benchmark::State& state) {
  const int size = int(state.range(0)), batch = int(state.range(1));
  cv::dnn::Net net = ilnet::opencv_vggm(nn::random_vggm_weights(1));
  const int shape[] = {batch, 3, size, size};
  cv::Mat blob(4, shape, CV_32F);
  cv::randu(blob, -128, 128);
  net.setInput(blob);
  net.forward();
  for (auto _ : state) {
    net.setInput(blob);
    benchmark::DoNotOptimize(net.forward());
  }
}
BENCHMARK(BM_OpenCvDnnVggm)->Args({299, 1})->Args({139, 1})->Args({107, 8})->Unit(benchmark::kMillisecond);

void BM_SgemmPeak(benchmark::State& state) {
  const int n = 1024;
  std::vector<float> a(n * n, 1.f), b(n * n, 0.5f), c(n * n);
  for (auto _ : state) {
    dnnl_sgemm('N', 'N', n, n, n, 1.f, a.data(), n, b.data(), n, 0.f, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * n * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SgemmPeak)->Unit(benchmark::kMillisecond);

}  // namespace
