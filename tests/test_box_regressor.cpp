// Bounding-box regression: offsets round-trip, and a regressor trained on
// features that depend linearly on a box's misplacement undoes synthetic
// shifts and scalings it has not seen.
#include <omp.h>

#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "track/box_regressor.hpp"

using namespace ilnet;
using namespace ilnet::track;

TEST(BoxRegressor, OffsetsRoundTrip) {
  const Box b{10, 20, 40, 30}, t{14, 18, 50, 27};
  const Box back = apply_offsets(b, offsets_between(b, t));
  EXPECT_NEAR(back.x, t.x, 1e-9);
  EXPECT_NEAR(back.y, t.y, 1e-9);
  EXPECT_NEAR(back.w, t.w, 1e-9);
  EXPECT_NEAR(back.h, t.h, 1e-9);
}

TEST(BoxRegressor, UndoesShiftsAndScalings) {
  const Box target{100, 80, 40, 60};
  const int dim = 64;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> shift(-0.3, 0.3), scale(-0.25, 0.25);
  // A fixed random linear map from the misplacement to the feature, plus noise.
  std::vector<double> map(dim * 4);
  for (double& v : map) v = normal(rng);
  auto feature_of = [&](const Box& b, float* out) {
    const BoxOffsets o = offsets_between(target, b);  // where the box sits relative to the target
    const double v[4] = {o.dx, o.dy, o.dw, o.dh};
    for (int k = 0; k < dim; ++k) {
      double f = 0.05 * normal(rng);
      for (int j = 0; j < 4; ++j) f += map[k * 4 + j] * v[j];
      out[k] = float(f);
    }
  };
  auto random_box = [&] {
    return apply_offsets(target, {shift(rng), shift(rng), scale(rng), scale(rng)});
  };
  Samples train(dim);
  std::vector<Box> boxes;
  for (int i = 0; i < 300; ++i) {
    boxes.push_back(random_box());
    feature_of(boxes.back(), train.grow(1));
  }
  BoxRegressor regressor(1e-4);
  EXPECT_FALSE(regressor.trained());
  regressor.fit(train, boxes, target);
  ASSERT_TRUE(regressor.trained());
  std::vector<float> f(dim);
  double before = 0, after = 0;
  for (int i = 0; i < 50; ++i) {
    const Box b = random_box();
    feature_of(b, f.data());
    const Box fixed = apply_offsets(b, regressor.predict(f.data(), 1.0, 1.0));
    before += 1 - iou(b, target);
    after += 1 - iou(fixed, target);
    EXPECT_GT(iou(fixed, target), 0.75) << i;
  }
  EXPECT_LT(after, 0.2 * before) << "mean 1 - IoU before " << before / 50 << ", after " << after / 50;
  // Predictions are clamped.
  feature_of(apply_offsets(target, {0.3, 0.3, 0.25, 0.25}), f.data());
  const BoxOffsets o = regressor.predict(f.data(), 0.1, 0.05);
  EXPECT_LE(std::abs(o.dx), 0.1);
  EXPECT_LE(std::abs(o.dw), 0.05);
  // Too few samples: untrained.
  BoxRegressor few;
  Samples three(dim);
  three.grow(3);
  few.fit(three, {target, target, target}, target);
  EXPECT_FALSE(few.trained());
}

// The dual form's Gram matrix against the plain triple loop, over a table of
// shapes (seeded random rows; sizes around the four-wide unrolling).
TEST(BoxRegressor, RowGramMatchesThePlainProduct) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (const auto& [n, d] : {std::pair{1, 1}, {2, 3}, {5, 4}, {7, 9}, {33, 17}, {64, 792}, {61, 1368}}) {
    std::vector<double> x(std::size_t(n) * d);
    for (double& v : x) v = value(rng);
    std::vector<double> got(std::size_t(n) * n, -1.0);
    row_gram(x.data(), n, d, got.data());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        double want = 0;
        for (int k = 0; k < d; ++k) want += x[std::size_t(i) * d + k] * x[std::size_t(j) * d + k];
        EXPECT_NEAR(got[std::size_t(i) * n + j], want, 1e-12 * (1 + d)) << n << "x" << d << " at " << i << "," << j;
      }
  }
}

// The rows are shared among the OpenMP team, each entry summed by one thread
// in one order: teams of 1, 2 and 3 (uneven chunks) give the same bits.
TEST(BoxRegressor, RowGramDoesNotDependOnTheTeamSize) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> value;
  const int n = 97, d = 1368;
  std::vector<double> x(std::size_t(n) * d);
  for (double& v : x) v = value(rng);
  const int before = omp_get_max_threads();
  const bool dynamic = omp_get_dynamic();
  omp_set_dynamic(0);  // the asked-for team, not fewer
  auto gram_with = [&](int threads, int& formed) {
    omp_set_num_threads(threads);
#pragma omp parallel
#pragma omp single
    formed = omp_get_num_threads();
    std::vector<double> g(std::size_t(n) * n);
    row_gram(x.data(), n, d, g.data());
    return g;
  };
  int formed = 0;
  const std::vector<double> one = gram_with(1, formed);
  for (int threads : {2, 3}) {
    const std::vector<double> many = gram_with(threads, formed);
    EXPECT_EQ(formed, threads) << "the team did not form";
    std::size_t differing = 0;
    for (std::size_t k = 0; k < one.size(); ++k) differing += one[k] != many[k];
    EXPECT_EQ(differing, 0u) << "entries that differ with " << threads << " threads";
  }
  omp_set_num_threads(before);
  omp_set_dynamic(dynamic);
}
