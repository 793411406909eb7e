// The heads' hot paths: scoring a mining pool and one SGD step.
#include <benchmark/benchmark.h>

#include <random>

#include "track/heads.hpp"

namespace {

std::vector<float> random_rows(int n, int dim) {
  std::mt19937 rng(1);
  std::normal_distribution<float> d(0.f, 1.f);
  std::vector<float> x(std::size_t(n) * dim);
  for (float& v : x) v = d(rng);
  return x;
}

void BM_HeadScore(benchmark::State& state) {
  const int n = int(state.range(0)), dim = int(state.range(1));
  ilnet::track::Mlp mlp(dim, 2, 1);
  const auto x = random_rows(n, dim);
  for (auto _ : state) benchmark::DoNotOptimize(mlp.probability(x.data(), n, 1));
}
BENCHMARK(BM_HeadScore)->Args({1024, 1368})->Args({169, 1368})->Args({1024, 4608})->Unit(benchmark::kMillisecond);

// 90 steps from a fresh initialisation, as in the first frame (reset() as
// each init() does). Arguments: mini-batch, inputs, classes (2: object
// head, 5: localisation head), and 1 for a bfloat16 first layer where the
// CPU has it (Mlp::set_bf16_training; the label says which ran).
void BM_HeadTrain90(benchmark::State& state) {
  const int n = int(state.range(0)), dim = int(state.range(1)), classes = int(state.range(2));
  const auto x = random_rows(n, dim);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) labels[i] = i % classes;
  ilnet::track::Mlp mlp(dim, classes, 1);
  mlp.set_bf16_training(state.range(3) != 0);
  state.SetLabel(mlp.bf16_training() ? "bf16" : "f32");
  for (auto _ : state) {
    mlp.reset(1);
    for (int it = 0; it < 90; ++it) benchmark::DoNotOptimize(mlp.train_step(x.data(), labels.data(), n, {}));
  }
}
BENCHMARK(BM_HeadTrain90)
    ->Args({128, 1368, 2, 0})
    ->Args({128, 1368, 2, 1})
    ->Args({65, 1368, 5, 0})
    ->Args({65, 1368, 5, 1})
    ->Args({128, 4608, 2, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
