// LaSOT / TrackingNet (pysot-toolkit) and GOT-10k measures: cases worked by
// hand, and a plain re-implementation over published per-frame results.
#include <cmath>
#include <filesystem>

#include "ilnet/data.hpp"
#include "ilnet/otb_eval.hpp"
#include "ilnet/report.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

ScoringRules rules(Protocol p, std::vector<std::uint8_t> absent = {}, int width = 0, int height = 0) {
  return {p, std::move(absent), width, height};
}

}  // namespace

TEST(BenchmarkMetrics, ContinuousOverlapIsOtbsPixelInclusiveOne) {
  // 10x10 boxes 5 px apart: 50 / 150 either way (whole pixels).
  EXPECT_NEAR(pysot_overlap({0, 0, 10, 10}, {5, 0, 10, 10}), 1.0 / 3, 1e-12);
  // Fractional boxes [0, 2.5) and [2, 4.5): 0.5 / 4.5. OTB's "- 1 ... + 1" cancels, so it agrees;
  // the protocols differ in which frames count, not in the overlap.
  EXPECT_NEAR(pysot_overlap({0, 0, 2.5, 1}, {2, 0, 2.5, 1}), 0.5 / 4.5, 1e-12);
  EXPECT_NEAR(otb_overlap({0, 0, 2.5, 1}, {2, 0, 2.5, 1}), 0.5 / 4.5, 1e-12);
  EXPECT_TRUE(std::isnan(pysot_overlap({0, 0, 0, 0}, {0, 0, 0, 0})));
}

TEST(BenchmarkMetrics, PysotLeavesAbsentFramesOutOfTheCountsButInTheDenominator) {
  const Box gt{0, 0, 10, 10};
  // Frames 0, 1 on target; 2 far off; 3 on target but absent.
  const std::vector<Box> truth(4, gt), result = {gt, gt, {100, 100, 10, 10}, gt};
  const SequenceScore s = score_sequence(truth, result, rules(Protocol::kPysot, {0, 0, 0, 1}));
  EXPECT_DOUBLE_EQ(s.curves.success[0], 0.5);     // 2 of 4 (OTB would give 3 of 4)
  EXPECT_DOUBLE_EQ(s.curves.success[19], 0.5);    // overlap 1 > 0.95
  EXPECT_DOUBLE_EQ(s.curves.precision[20], 0.5);
  EXPECT_DOUBLE_EQ(s.overlap[3], -1);             // left out of the ROC and first-failure too
  const SequenceScore otb = score_sequence(truth, result);
  EXPECT_DOUBLE_EQ(otb.curves.success[0], 0.75);
}

TEST(BenchmarkMetrics, PysotSuccessAtOneAndMissingOrNanResults) {
  const Box gt{0, 0, 10, 10};
  const std::vector<Box> truth(3, gt);
  const double nan = std::nan("");
  // A NaN box and a missing line fail; OTB would carry the previous box over the NaN.
  const SequenceScore s = score_sequence(truth, {gt, {nan, nan, nan, nan}}, rules(Protocol::kPysot));
  EXPECT_NEAR(s.curves.success[0], 1.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(s.curves.success[20], 0.0);  // overlap 1 is not > 1
  EXPECT_NEAR(s.curves.precision[0], 1.0 / 3, 1e-12);
  const SequenceScore otb = score_sequence(truth, {gt, {nan, nan, nan, nan}});
  EXPECT_NEAR(otb.curves.success[0], 2.0 / 3, 1e-12);
}

TEST(BenchmarkMetrics, NormalisedPrecisionDividesByTheGroundTruthSize) {
  // Result shifted by (1, 2) on a 10x20 target: normalised distance sqrt(0.1^2 + 0.1^2) = 0.1414.
  const SequenceScore s = score_sequence({{0, 0, 10, 20}}, {{1, 2, 10, 20}}, rules(Protocol::kPysot));
  EXPECT_DOUBLE_EQ(s.curves.norm_precision[14], 0.0);
  EXPECT_DOUBLE_EQ(s.curves.norm_precision[15], 1.0);
  EXPECT_NEAR(s.curves.norm_precision_auc(), 36.0 / 51, 1e-12);  // thresholds 0.15 .. 0.50
  // In pixels the same shift is sqrt(5) = 2.24: precision passes from 3 px on.
  EXPECT_DOUBLE_EQ(s.curves.precision[2], 0.0);
  EXPECT_DOUBLE_EQ(s.curves.precision[3], 1.0);
}

TEST(BenchmarkMetrics, Got10kPoolsTheVisibleFramesAfterTheFirstOverAllSequences) {
  const Box gt{0, 0, 10, 10}, half{5, 0, 10, 10};  // IoU 1/3
  // A: frame 0 (never scored), frame 1 at 1/3, frame 2 absent. B: frames 1 and 2 exact.
  const SequenceScore a = score_sequence({gt, gt, gt}, {gt, half, {90, 90, 5, 5}}, rules(Protocol::kGot10k, {0, 0, 1}));
  const SequenceScore b = score_sequence({gt, gt, gt}, {half, gt, gt}, rules(Protocol::kGot10k));
  ASSERT_EQ(a.got_ious.size(), 1u);
  EXPECT_NEAR(a.got_ious[0], 1.0 / 3, 1e-12);
  ASSERT_EQ(b.got_ious.size(), 2u);
  const auto m = got10k_measures({&a, &b});
  ASSERT_TRUE(m);
  EXPECT_EQ(m->frames, 3u);
  EXPECT_NEAR(m->ao, (1.0 / 3 + 2) / 3, 1e-12);  // 7/9 pooled; sequence by sequence it would be 2/3
  EXPECT_NEAR(m->sr50, 2.0 / 3, 1e-12);
  EXPECT_NEAR(m->sr75, 2.0 / 3, 1e-12);
  EXPECT_FALSE(got10k_measures({}));
}

TEST(BenchmarkMetrics, Got10kClipsBothBoxesToTheFrame) {
  // 0-based x 94 is 95 in the file: a 10-wide box there reaches 105 in a 100-wide frame, clipped to 5.
  const Box truth{94, 0, 5, 10}, result{94, 0, 10, 10};
  EXPECT_NEAR(got10k_iou(result, truth, 100, 100), 1.0, 1e-12);
  EXPECT_NEAR(got10k_iou(result, truth, 0, 0), 0.5, 1e-12);  // frame size unknown: not clipped
}

TEST(BenchmarkMetrics, DatasetsAreScoredByTheirOwnToolkitsRules) {
  Annotation a;
  a.format = DatasetFormat::kLasot;
  a.absent = {0, 1};
  EXPECT_EQ(scoring_rules(a).protocol, Protocol::kPysot);
  EXPECT_EQ(scoring_rules(a).absent, a.absent);
  a.format = DatasetFormat::kTrackingNet;
  EXPECT_EQ(scoring_rules(a).protocol, Protocol::kPysot);
  a.format = DatasetFormat::kGot10k;
  EXPECT_EQ(scoring_rules(a).protocol, Protocol::kGot10k);
  for (auto f : {DatasetFormat::kOtb, DatasetFormat::kUav123, DatasetFormat::kVot}) {
    a.format = f;
    EXPECT_EQ(scoring_rules(a).protocol, Protocol::kOtb);
    EXPECT_TRUE(scoring_rules(a).absent.empty());  // the OTB toolkit has no absent frames
  }
}

// MDNet's published per-frame OTB-100 results, scored by pysot's rules, and
// by a plain loop written from the toolkit's description.
TEST(BenchmarkMetrics, PysotRulesOnPublishedResultsMatchAPlainReimplementation) {
  ILNET_REQUIRE_SHARED();
  const fs::path otb100 = shared_dir() / "data" / "otb100";
  const auto annotations = load_annotations(otb100);
  ASSERT_EQ(annotations.size(), 100u);
  double auc = 0, p20 = 0, norm = 0;
  double plain_auc = 0, plain_p20 = 0, plain_norm = 0;
  std::size_t scored = 0;
  for (const auto& a : annotations) {
    const fs::path file = shared_dir() / "data" / "results" / "OTB100" / "MDNet" / (a.name + ".txt");
    if (!fs::exists(file)) continue;
    const auto result = read_box_file(file);
    const SequenceScore s = score_sequence(a.groundtruth, result, rules(Protocol::kPysot));
    auc += s.curves.auc(), p20 += s.curves.precision20(), norm += s.curves.norm_precision_auc();
    // The plain version: per frame, then per threshold.
    const double n = double(a.groundtruth.size());
    double success_sum = 0, within20 = 0, norm_sum = 0;
    for (int t = 0; t <= 20; ++t) {
      double count = 0;
      for (std::size_t i = 0; i < result.size(); ++i) {
        const Box& g = a.groundtruth[i];
        const Box& r = result[i];
        if (!(g.w > 0 && g.h > 0)) continue;
        const double ix = std::max(0.0, std::min(g.x + g.w, r.x + r.w) - std::max(g.x, r.x));
        const double iy = std::max(0.0, std::min(g.y + g.h, r.y + r.h) - std::max(g.y, r.y));
        const double iou = std::min(1.0, ix * iy / (g.w * g.h + r.w * r.h - ix * iy));
        count += iou > t * 0.05;
      }
      success_sum += count / n;
    }
    for (int t = 0; t <= 50; ++t) {
      double count = 0;
      for (std::size_t i = 0; i < a.groundtruth.size(); ++i) {
        const Box& g = a.groundtruth[i];
        const double gx = g.x + 1 + (g.w - 1) / 2, gy = g.y + 1 + (g.h - 1) / 2;  // 1-based centres
        const double w = g.w + 1e-16, h = g.h + 1e-16;                              // pysot's guard
        if (!(gx / w > 0 && gy / h > 0)) {
          count += 1;  // the toolkit's -1: a pass
          continue;
        }
        if (i >= result.size()) continue;
        const Box& r = result[i];
        const double rx = r.x + 1 + (r.w - 1) / 2, ry = r.y + 1 + (r.h - 1) / 2;
        count += std::hypot(rx / w - gx / w, ry / h - gy / h) <= t / 100.0;
      }
      norm_sum += count / n;
    }
    for (std::size_t i = 0; i < a.groundtruth.size(); ++i) {
      const Box& g = a.groundtruth[i];
      const double gx = g.x + 1 + (g.w - 1) / 2, gy = g.y + 1 + (g.h - 1) / 2;
      if (!(gx > 0 && gy > 0)) within20 += 1;
      else if (i < result.size())
        within20 += std::hypot(result[i].x + (result[i].w - 1) / 2 - (g.x + (g.w - 1) / 2),
                               result[i].y + (result[i].h - 1) / 2 - (g.y + (g.h - 1) / 2)) <= 20;
    }
    plain_auc += success_sum / 21, plain_p20 += within20 / n, plain_norm += norm_sum / 51;
    ++scored;
  }
  ASSERT_EQ(scored, 100u);
  EXPECT_NEAR(auc / scored, plain_auc / scored, 1e-12);
  EXPECT_NEAR(p20 / scored, plain_p20 / scored, 1e-12);
  EXPECT_NEAR(norm / scored, plain_norm / scored, 1e-12);
  // Continuous overlap and no carried-over boxes change MDNet's OTB score
  // (0.6776 by the OTB toolkit's rules) only slightly.
  EXPECT_NEAR(auc / scored, 0.6776, 0.02);
}
