// Micro-benchmarks of the evaluation path (the CNN engine's benchmarks join
// here with issue 3).
#include <benchmark/benchmark.h>

#include <random>

#include "ilnet/otb_eval.hpp"

static void BM_ScoreSequence(benchmark::State& state) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> pos(1, 400), size(10, 80);
  std::vector<ilnet::Box> gt, res;
  for (int i = 0; i < state.range(0); ++i) {
    gt.push_back({pos(rng), pos(rng), size(rng), size(rng)});
    res.push_back({gt.back().x + 3, gt.back().y - 2, gt.back().w * 1.1, gt.back().h});
  }
  for (auto _ : state) benchmark::DoNotOptimize(ilnet::score_sequence(gt, res));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ScoreSequence)->Arg(1000)->Arg(10000);

BENCHMARK_MAIN();
