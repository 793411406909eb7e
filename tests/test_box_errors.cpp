// The size and centre oracles and the biases of `ilnet score --box-errors`,
// on boxes whose errors are known by construction.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ilnet/box_errors.hpp"

using namespace ilnet;

namespace {

std::vector<Box> truth(int frames) {
  std::vector<Box> gt;
  for (int i = 0; i < frames; ++i) gt.push_back({10.0 + 3 * i, 20.0 + i, 40, 60});
  return gt;
}

}  // namespace

TEST(BoxErrors, PerfectBoxesLoseNothing) {
  const auto gt = truth(12);
  const BoxErrors e = box_errors(gt, gt);
  EXPECT_NEAR(e.auc, 20.0 / 21.0, 1e-12);  // an overlap of 1 passes 20 of the 21 thresholds
  EXPECT_DOUBLE_EQ(e.auc_true_size, e.auc);
  EXPECT_DOUBLE_EQ(e.auc_true_centre, e.auc);
  EXPECT_EQ(e.frames_on_target, gt.size());
  for (double v : {e.centre_dx, e.centre_dy, e.log_width, e.log_height, e.aspect_error}) EXPECT_NEAR(v, 0, 1e-12);
}

// Every box but the first a quarter of the width to the right: its size is
// right (the size oracle changes nothing), the centre oracle makes it
// perfect, and the bias is +0.25 widths.
TEST(BoxErrors, AShiftCostsOnlyTheCentre) {
  const auto gt = truth(10);
  auto result = gt;
  for (std::size_t i = 1; i < result.size(); ++i) result[i].x += 0.25 * gt[i].w;
  const BoxErrors e = box_errors(gt, result);
  EXPECT_LT(e.auc, 0.9);
  EXPECT_DOUBLE_EQ(e.auc_true_size, e.auc);
  EXPECT_NEAR(e.auc_true_centre, 20.0 / 21.0, 1e-12);
  EXPECT_NEAR(e.centre_dx, 0.25 * 9 / 10, 1e-12);  // frame 1 is the truth itself
  EXPECT_NEAR(e.centre_dy, 0, 1e-12);
  EXPECT_NEAR(e.log_width, 0, 1e-12);
  EXPECT_NEAR(e.aspect_error, 0, 1e-12);
}

// Every box 1.5 times too wide, centred right: the size oracle makes it
// perfect, the centre oracle changes nothing, log w = log 1.5 and so is the
// aspect error; log h = 0.
TEST(BoxErrors, AWidthErrorCostsOnlyTheSize) {
  const auto gt = truth(8);
  auto result = gt;
  for (auto& b : result) b = {b.center_x() - 0.75 * b.w, b.y, 1.5 * b.w, b.h};
  const BoxErrors e = box_errors(gt, result);
  EXPECT_LT(e.auc, 0.9);
  EXPECT_NEAR(e.auc_true_size, 20.0 / 21.0, 1e-12);
  EXPECT_DOUBLE_EQ(e.auc_true_centre, e.auc);
  EXPECT_NEAR(e.log_width, std::log(1.5), 1e-12);
  EXPECT_NEAR(e.log_height, 0, 1e-12);
  EXPECT_NEAR(e.aspect_error, std::log(1.5), 1e-12);
  EXPECT_NEAR(e.centre_dx, 0, 1e-12);
}

// Frames off the target (no overlap), without a size, or with an invalid
// ground truth take no part in the biases, and the oracles leave boxes
// without a size as they are; a short result scores its missing frames as
// failures, as score_sequence() does.
TEST(BoxErrors, FramesOffTheTargetOrWithoutASizeAreLeftOut) {
  auto gt = truth(6);
  auto result = gt;
  result[1].x += 500;             // off the target: the centre oracle puts it back
  result[2] = {0, 0, 0, 0};       // no size: a failure in every column
  result[3].x += 0.5 * gt[3].w;   // on the target, half a width right
  gt[4] = {0, 0, 0, 0};           // invalid ground truth: not scored
  result.pop_back();              // frame 6 missing
  const BoxErrors e = box_errors(gt, result);
  EXPECT_EQ(e.frames_on_target, 2u);  // frames 1 and 4
  EXPECT_NEAR(e.centre_dx, 0.25, 1e-12);
  const SequenceScore plain = score_sequence(gt, result);
  EXPECT_DOUBLE_EQ(e.auc, plain.curves.auc());
  EXPECT_GT(e.auc_true_centre, e.auc);
  // With the truth's centre: frames 1, 2 and 4 on the truth, 3 still without a size.
  const std::vector<Box> moved = {gt[0], gt[1], result[2], gt[3], result[4]};
  EXPECT_NEAR(e.auc_true_centre, score_sequence(gt, moved).curves.auc(), 1e-12);
}

// Seeded random boxes, with empty, negative, infinite and NaN sizes and
// positions among them: every field finite, the AUCs within [0, 1], the
// biases' frames among those scored.
TEST(BoxErrors, RandomBoxesGiveFiniteErrors) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> pos(-50, 250), size(-5, 120), pick(0, 1);
  const double specials[] = {0.0, -1.0, std::nan(""), INFINITY, -INFINITY, 1e300};
  auto random_box = [&] {
    Box b{pos(rng), pos(rng), size(rng), size(rng)};
    if (pick(rng) < 0.15) {
      double* fields[] = {&b.x, &b.y, &b.w, &b.h};
      *fields[rng() % 4] = specials[rng() % 6];
    }
    return b;
  };
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t frames = 1 + rng() % 30;
    std::vector<Box> gt(frames), result(1 + rng() % frames);
    for (auto& b : gt) b = random_box();
    for (auto& b : result) b = random_box();
    const BoxErrors e = box_errors(gt, result);
    for (double v : {e.auc, e.auc_true_size, e.auc_true_centre}) {
      EXPECT_GE(v, 0.0) << trial;
      EXPECT_LE(v, 1.0) << trial;
    }
    for (double v : {e.centre_dx, e.centre_dy, e.log_width, e.log_height, e.aspect_error})
      EXPECT_TRUE(std::isfinite(v)) << trial;
    EXPECT_LE(e.frames_on_target, result.size());
  }
}
