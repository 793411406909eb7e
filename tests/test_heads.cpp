// The online heads (heads.hpp): gradients against finite differences and
// naive backpropagation, the forward pass against a naive reference over a
// table of shapes, training, bfloat16 ranking and training, reset.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "ilnet/error.hpp"
#include "track/heads.hpp"

using namespace ilnet;
using namespace ilnet::track;

TEST(Heads, GradientsMatchFiniteDifferences) {
  const int in = 12, n = 5;
  for (int classes : {2, 5}) {
    Mlp mlp(in, classes, 7, 8);
    std::mt19937 rng(3);
    std::normal_distribution<float> d(0.f, 1.f);
    std::vector<float> x(n * in);
    for (float& v : x) v = d(rng);
    std::vector<int> labels(n);
    for (int i = 0; i < n; ++i) labels[i] = i % classes;
    std::vector<std::vector<float>> grads;
    mlp.loss_and_gradient(x.data(), labels.data(), n, grads);
    auto params = mlp.parameters();
    ASSERT_EQ(params.size(), grads.size());
    std::vector<std::vector<float>> unused;
    for (std::size_t p = 0; p < params.size(); ++p)
      for (std::size_t i = 0; i < params[p]->size(); i += std::max<std::size_t>(1, params[p]->size() / 7)) {
        float& w = (*params[p])[i];
        const float saved = w, h = 1e-2f;
        w = saved + h;
        const double up = mlp.loss_and_gradient(x.data(), labels.data(), n, unused);
        w = saved - h;
        const double down = mlp.loss_and_gradient(x.data(), labels.data(), n, unused);
        w = saved;
        const double numeric = (up - down) / (2 * h);
        EXPECT_NEAR(grads[p][i], numeric, 2e-3 + 2e-2 * std::abs(numeric)) << "param " << p << " index " << i;
      }
  }
}

namespace {

// 60 SGD steps on 128 rows of `in` normal numbers whose first `signal`
// carry +-shift by class (seeded by data_seed) halve the loss and classify
// 90% of the rows.
void expect_training_separates(Mlp& mlp, int in, unsigned data_seed, float shift, int signal) {
  const int n = 128;
  std::mt19937 rng(data_seed);
  std::normal_distribution<float> d(0.f, 1.f);
  std::vector<float> x(std::size_t(n) * in);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = i % 2;
    for (int k = 0; k < in; ++k) x[std::size_t(i) * in + k] = d(rng) + (labels[i] ? shift : -shift) * (k < signal);
  }
  std::vector<std::vector<float>> g;
  const float before = mlp.loss_and_gradient(x.data(), labels.data(), n, g);
  for (int it = 0; it < 60; ++it) mlp.train_step(x.data(), labels.data(), n, SgdParams{5e-4f});
  const float after = mlp.loss_and_gradient(x.data(), labels.data(), n, g);
  EXPECT_LT(after, 0.5f * before);
  const auto p = mlp.probability(x.data(), n, 1);
  int correct = 0;
  for (int i = 0; i < n; ++i) correct += (p[i] > 0.5f) == (labels[i] == 1);
  EXPECT_GT(correct, n * 9 / 10);
}

}  // namespace

// Training lowers the loss and separates two classes.
TEST(Heads, TrainingSeparatesObjectFromBackground) {
  Mlp mlp(40, 2, 11, 64);
  expect_training_separates(mlp, 40, 5, 1.f, 8);
}

namespace {

std::vector<float> random_rows(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.f, 1.f);
  std::vector<float> x(std::size_t(n) * dim);
  for (float& v : x) v = d(rng);
  return x;
}

// A few SGD steps, so that weights and biases are no longer their initial values.
void train_a_little(Mlp& mlp, int steps) {
  const int n = 32;
  const auto x = random_rows(n, mlp.inputs(), 17);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) labels[i] = i % mlp.classes();
  for (int s = 0; s < steps; ++s) mlp.train_step(x.data(), labels.data(), n, SgdParams{1e-3f});
}

// The heads' forward pass written out: x W^T + b, ReLU, twice, then x W^T + b.
std::vector<double> naive_logits(Mlp& mlp, const std::vector<float>& x, int n) {
  const auto p = mlp.parameters();
  std::vector<double> in(x.begin(), x.end());
  int width = mlp.inputs();
  for (int l = 0; l < 3; ++l) {
    const std::vector<float>&w = *p[2 * l], &b = *p[2 * l + 1];
    const int out_width = int(b.size());
    std::vector<double> out(std::size_t(n) * out_width);
    for (int i = 0; i < n; ++i)
      for (int o = 0; o < out_width; ++o) {
        double acc = b[o];
        for (int k = 0; k < width; ++k) acc += double(w[std::size_t(o) * width + k]) * in[std::size_t(i) * width + k];
        out[std::size_t(i) * out_width + o] = l < 2 ? std::max(acc, 0.0) : acc;
      }
    in = std::move(out), width = out_width;
  }
  return in;
}

}  // namespace

struct HeadShape {
  int n, inputs, hidden, classes;
};

class HeadForward : public ::testing::TestWithParam<HeadShape> {};

TEST_P(HeadForward, MatchesNaiveReference) {
  const HeadShape s = GetParam();
  Mlp mlp(s.inputs, s.classes, 5, s.hidden);
  train_a_little(mlp, 3);
  const auto x = random_rows(s.n, s.inputs, 23);
  std::vector<float> z(std::size_t(s.n) * s.classes);
  mlp.logits(x.data(), s.n, z.data());
  const auto ref = naive_logits(mlp, x, s.n);
  double scale = 0;
  for (double v : ref) scale = std::max(scale, std::abs(v));
  for (std::size_t i = 0; i < z.size(); ++i) ASSERT_NEAR(z[i], ref[i], 1e-4 * scale + 1e-6) << "logit " << i;
  // margin() and probability() are functions of the same logits.
  const int k = s.classes - 1;
  const auto margin = mlp.margin(x.data(), s.n, k);
  const auto prob = mlp.probability(x.data(), s.n, k);
  for (int i = 0; i < s.n; ++i) {
    double other = -1e300, sum = 0;
    for (int c = 0; c < s.classes; ++c) {
      if (c != k) other = std::max(other, ref[std::size_t(i) * s.classes + c]);
      sum += std::exp(ref[std::size_t(i) * s.classes + c] - ref[std::size_t(i) * s.classes + k]);
    }
    ASSERT_NEAR(margin[i], ref[std::size_t(i) * s.classes + k] - other, 2e-4 * scale + 1e-6);
    ASSERT_NEAR(prob[i], 1.0 / sum, 1e-4);
  }
}

// The batch sizes the trackers use (mini-batches 128 and 65, the mining pool,
// candidate grids) and odd ones.
INSTANTIATE_TEST_SUITE_P(Shapes, HeadForward,
                         ::testing::Values(HeadShape{1, 12, 8, 2}, HeadShape{5, 40, 64, 5}, HeadShape{128, 1368, 512, 2},
                                           HeadShape{65, 1368, 512, 5}, HeadShape{169, 1368, 512, 2},
                                           HeadShape{1024, 100, 512, 2}, HeadShape{3, 4608, 512, 2}),
                         [](const ::testing::TestParamInfo<HeadShape>& info) {
                           const HeadShape& s = info.param;
                           return "n" + std::to_string(s.n) + "_in" + std::to_string(s.inputs) + "_hidden" +
                                  std::to_string(s.hidden) + "_k" + std::to_string(s.classes);
                         });

// The gradients at the trackers' batch sizes against backpropagation written
// out in double (the finite-difference test covers the small shapes).
TEST(Heads, GradientsMatchNaiveBackpropagation) {
  for (auto [n, in, classes] : {std::tuple{128, 1368, 2}, std::tuple{65, 1368, 5}}) {
    Mlp mlp(in, classes, 13);
    train_a_little(mlp, 3);
    const auto x = random_rows(n, in, 41);
    std::vector<int> labels(n);
    for (int i = 0; i < n; ++i) labels[i] = (i * 7) % classes;
    std::vector<std::vector<float>> grads;
    mlp.loss_and_gradient(x.data(), labels.data(), n, grads);

    const auto p = mlp.parameters();
    // Forward, keeping every layer's input.
    std::vector<std::vector<double>> acts{std::vector<double>(x.begin(), x.end())};
    std::vector<int> widths{in};
    for (int l = 0; l < 3; ++l) {
      const std::vector<float>&w = *p[2 * l], &b = *p[2 * l + 1];
      const int win = widths.back(), wout = int(b.size());
      std::vector<double> out(std::size_t(n) * wout);
      for (int i = 0; i < n; ++i)
        for (int o = 0; o < wout; ++o) {
          double acc = b[o];
          for (int k = 0; k < win; ++k) acc += double(w[std::size_t(o) * win + k]) * acts.back()[std::size_t(i) * win + k];
          out[std::size_t(i) * wout + o] = l < 2 ? std::max(acc, 0.0) : acc;
        }
      acts.push_back(std::move(out)), widths.push_back(wout);
    }
    // Softmax cross-entropy, summed over the batch.
    std::vector<double> dy(acts[3]);
    for (int i = 0; i < n; ++i) {
      double* z = &dy[std::size_t(i) * classes];
      const double m = *std::max_element(z, z + classes);
      double sum = 0;
      for (int c = 0; c < classes; ++c) sum += std::exp(z[c] - m);
      for (int c = 0; c < classes; ++c) z[c] = std::exp(z[c] - m) / sum - (c == labels[i]);
    }
    for (int l = 2; l >= 0; --l) {
      const std::vector<float>& w = *p[2 * l];
      const int win = widths[l], wout = widths[l + 1];
      const auto& input = acts[l];
      double scale = 0;
      std::vector<double> dw(std::size_t(wout) * win, 0.0), db(wout, 0.0), dx(std::size_t(n) * win, 0.0);
      for (int i = 0; i < n; ++i)
        for (int o = 0; o < wout; ++o) {
          const double g = dy[std::size_t(i) * wout + o];
          db[o] += g;
          for (int k = 0; k < win; ++k) {
            dw[std::size_t(o) * win + k] += g * input[std::size_t(i) * win + k];
            dx[std::size_t(i) * win + k] += g * w[std::size_t(o) * win + k];
          }
        }
      for (double v : dw) scale = std::max(scale, std::abs(v));
      for (std::size_t j = 0; j < dw.size(); ++j)
        ASSERT_NEAR(grads[2 * l][j], dw[j], 1e-4 * scale + 1e-7) << "layer " << l << " weight " << j;
      for (int o = 0; o < wout; ++o) ASSERT_NEAR(grads[2 * l + 1][o], db[o], 1e-4 * scale + 1e-7) << "layer " << l;
      for (std::size_t j = 0; j < dx.size(); ++j) dx[j] = input[j] > 0 ? dx[j] : 0.0;  // through the ReLU below
      dy = std::move(dx);
    }
  }
}

// Hard-negative mining ranks in bfloat16 (where the CPU has it): the margins
// stay close to float's and the 96 best of 1024 are nearly the same set.
TEST(Heads, RankingMarginAgreesWithMargin) {
  const int n = 1024, in = 1368, top = 96;
  Mlp mlp(in, 2, 9);
  train_a_little(mlp, 10);
  const auto x = random_rows(n, in, 31);
  std::vector<const float*> rows;
  for (int i = n - 1; i >= 0; --i) rows.push_back(x.data() + std::size_t(i) * in);  // gathered, out of order
  const auto fast = mlp.ranking_margin(rows.data(), n, 1);
  std::vector<float> exact_in_order = mlp.margin(x.data(), n, 1), exact(n);
  for (int i = 0; i < n; ++i) exact[i] = exact_in_order[n - 1 - i];
  const auto [lo, hi] = std::minmax_element(exact.begin(), exact.end());
  const double spread = *hi - *lo;
  ASSERT_GT(spread, 0);
  for (int i = 0; i < n; ++i) ASSERT_NEAR(fast[i], exact[i], 0.02 * spread) << "row " << i;
  auto best = [&](const std::vector<float>& m) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + top, order.end(), [&](int a, int b) { return m[a] > m[b]; });
    return std::set<int>(order.begin(), order.begin() + top);
  };
  const auto a = best(fast), b = best(exact);
  int common = 0;
  for (int i : a) common += int(b.count(i));
  EXPECT_GE(common, top * 9 / 10);
  // Rows prepared once score as the same rows unprepared, in any window.
  Mlp::RankingRows prepared;
  mlp.prepare_ranking(rows.data(), n, prepared);
  EXPECT_EQ(mlp.ranking_margin(prepared, 0, n, 1), fast);
  const std::vector<const float*> window(rows.begin() + 100, rows.begin() + 300);
  EXPECT_EQ(mlp.ranking_margin(prepared, 100, 200, 1), mlp.ranking_margin(window.data(), 200, 1));
  EXPECT_TRUE(mlp.ranking_margin(prepared, n, 0, 1).empty());
  EXPECT_THROW(mlp.ranking_margin(prepared, n - 10, 11, 1), Error);
  EXPECT_THROW(mlp.ranking_margin(prepared, -1, 5, 1), Error);
  if (!Mlp::bf16_ranking()) {  // then it is margin() of the rows gathered in their order, bit for bit
    std::vector<float> gathered(std::size_t(n) * in);
    for (int i = 0; i < n; ++i) std::copy(rows[i], rows[i] + in, gathered.data() + std::size_t(i) * in);
    EXPECT_EQ(fast, mlp.margin(gathered.data(), n, 1));
  }
}

// reset() gives the state of a new instance: weights, momenta and the dropout coins.
TEST(Heads, ResetEqualsFreshInstance) {
  Mlp used(30, 5, 4, 16), fresh(30, 5, 4, 16);
  used.set_bf16_training(true);
  const auto x = random_rows(7, 30, 3);
  const std::vector<const float*> rows{x.data(), x.data() + 30, x.data() + 60};
  train_a_little(used, 5);
  used.ranking_margin(rows.data(), 3, 2);  // a bfloat16 copy of the trained weights, if any
  used.reset(4);
  EXPECT_EQ(used.ranking_margin(rows.data(), 3, 2), fresh.ranking_margin(rows.data(), 3, 2));
  EXPECT_EQ(used.bf16_training(), Mlp::bf16_ranking());  // the setting stays
  used.set_bf16_training(false);
  train_a_little(used, 2);
  train_a_little(fresh, 2);
  EXPECT_EQ(used.margin(x.data(), 7, 2), fresh.margin(x.data(), 7, 2));
  // Through another seed and back (reset() keeps the last seed's initial state).
  Mlp fresh_other(30, 5, 6, 16);
  used.reset(6);
  train_a_little(used, 2);
  train_a_little(fresh_other, 2);
  EXPECT_EQ(used.margin(x.data(), 7, 2), fresh_other.margin(x.data(), 7, 2));
  used.reset(4);
  train_a_little(used, 2);
  EXPECT_EQ(used.margin(x.data(), 7, 2), fresh.margin(x.data(), 7, 2));
}

// A training step with the first layer in bfloat16 (where the CPU has it)
// moves every parameter nearly as the float step does, from the same state
// and dropout coins; where the CPU lacks it, bf16_training() is off and the
// steps are the same bits.
TEST(Heads, Bf16TrainingStepFollowsTheFloatStep) {
  for (auto [n, in, classes] : {std::tuple{128, 1368, 2}, std::tuple{65, 1368, 5}}) {
    Mlp exact(in, classes, 21), mixed(in, classes, 21);
    train_a_little(exact, 3);
    train_a_little(mixed, 3);
    mixed.set_bf16_training(true);
    EXPECT_FALSE(exact.bf16_training());
    EXPECT_EQ(mixed.bf16_training(), Mlp::bf16_ranking());
    const auto x = random_rows(n, in, 43);
    std::vector<int> labels(n);
    for (int i = 0; i < n; ++i) labels[i] = (i * 7) % classes;
    std::vector<std::vector<float>> before;
    for (const auto* p : exact.parameters()) before.push_back(*p);
    std::vector<const float*> rows;
    for (int i = 0; i < n; ++i) rows.push_back(x.data() + std::size_t(i) * in);
    mixed.ranking_margin(rows.data(), n, 1);  // converts the weights before the step
    const float loss_exact = exact.train_step(x.data(), labels.data(), n, SgdParams{1e-3f});
    const float loss_mixed = mixed.train_step(x.data(), labels.data(), n, SgdParams{1e-3f});
    // The step's bfloat16 weights are not reused for ranking once stale:
    // the mixed head ranks as a head given its new weights afresh (below).
    const auto ranked_after_step = mixed.ranking_margin(rows.data(), n, 1);
    EXPECT_NEAR(loss_mixed, loss_exact, 0.01 * std::abs(loss_exact));
    const auto pe = exact.parameters(), pm = mixed.parameters();
    for (std::size_t t = 0; t < pe.size(); ++t) {
      double moved = 0, apart = 0;
      for (std::size_t i = 0; i < pe[t]->size(); ++i) {
        const double step = double((*pe[t])[i]) - before[t][i], other = double((*pm[t])[i]) - before[t][i];
        moved += step * step, apart += (step - other) * (step - other);
      }
      ASSERT_GT(moved, 0) << "parameter " << t;
      if (!Mlp::bf16_ranking()) EXPECT_EQ(*pm[t], *pe[t]) << "parameter " << t;
      // Random rows and labels: the per-sample gradients mostly cancel, so
      // their sum's relative rounding error is well above bfloat16's 0.4%.
      else EXPECT_LT(std::sqrt(apart / moved), 0.05) << "parameter " << t << ", n " << n;
    }
    Mlp copy(in, classes, 0);
    const auto pc = copy.parameters();
    for (std::size_t t = 0; t < pc.size(); ++t) *pc[t] = *pm[t];
    EXPECT_EQ(ranked_after_step, copy.ranking_margin(rows.data(), n, 1));
  }
}

// Training with the first layer in bfloat16 separates the classes as well
// (the float run: TrainingSeparatesObjectFromBackground), over the steps
// and weight changes of many calls.
TEST(Heads, Bf16TrainingSeparatesObjectFromBackground) {
  if (!Mlp::bf16_ranking()) GTEST_SKIP() << "no native bfloat16 on this CPU: the float run is the other test";
  Mlp mlp(300, 2, 12, 64);
  mlp.set_bf16_training(true);
  expect_training_separates(mlp, 300, 6, 0.5f, 20);
}
