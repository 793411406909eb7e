#include <cmath>
#include <filesystem>
#include <limits>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/otb_eval.hpp"
#include "ilnet/report.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(OtbEval, OverlapIsPixelInclusive) {
  // 10x10 boxes shifted by 5 px: the toolkit counts 5 shared columns of 10 rows.
  EXPECT_DOUBLE_EQ(otb_overlap({1, 1, 10, 10}, {6, 1, 10, 10}), 50.0 / 150.0);
  // Touching boxes: right edge of A is x + w - 1 = 10, B starts at 11: no overlap.
  EXPECT_DOUBLE_EQ(otb_overlap({1, 1, 10, 10}, {11, 1, 10, 10}), 0.0);
  // One shared column under the inclusive convention.
  EXPECT_DOUBLE_EQ(otb_overlap({1, 1, 10, 10}, {10, 1, 10, 10}), 10.0 / 190.0);
  EXPECT_DOUBLE_EQ(otb_overlap({3, 4, 7, 9}, {3, 4, 7, 9}), 1.0);
}

TEST(OtbEval, CenterErrorUsesToolkitCentre) {
  EXPECT_DOUBLE_EQ(otb_center_error({1, 1, 10, 10}, {4, 5, 10, 10}), 5.0);
  // Centre of (1,1,10,10) is (5.5,5.5); of (1,1,4,4) it is (2.5,2.5).
  EXPECT_DOUBLE_EQ(otb_center_error({1, 1, 10, 10}, {1, 1, 4, 4}), std::sqrt(18.0));
}

TEST(OtbEval, PerfectResultScoresTwentyOfTwentyOneThresholds) {
  std::vector<Box> gt = {{1, 1, 10, 10}, {2, 2, 10, 10}, {3, 3, 10, 10}};
  const auto s = score_sequence(gt, gt);
  // overlap 1 > t for t < 1, not for t = 1 (strict comparison).
  EXPECT_DOUBLE_EQ(s.curves.auc(), 20.0 / 21.0);
  EXPECT_DOUBLE_EQ(s.curves.success[20], 0.0);
  EXPECT_DOUBLE_EQ(s.curves.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(s.curves.precision20(), 1.0);
}

TEST(OtbEval, FirstFrameIsSetToGroundTruth) {
  std::vector<Box> gt = {{1, 1, 10, 10}, {1, 1, 10, 10}};
  std::vector<Box> res = {{100, 100, 10, 10}, {1, 1, 10, 10}};
  EXPECT_DOUBLE_EQ(score_sequence(gt, res).overlap[0], 1.0);
}

TEST(OtbEval, InvalidResultTakesThePreviousBox) {
  std::vector<Box> gt(4, Box{1, 1, 10, 10});
  std::vector<Box> res = {{1, 1, 10, 10}, {6, 1, 10, 10}, {kNaN, kNaN, kNaN, kNaN}, {3, 3, 0, 10}};
  const auto s = score_sequence(gt, res);
  EXPECT_DOUBLE_EQ(s.overlap[1], 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(s.overlap[2], 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(s.overlap[3], 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(s.center_error[3], 5.0);
}

TEST(OtbEval, MissingResultLinesAreFailures) {
  std::vector<Box> gt(4, Box{1, 1, 10, 10});
  std::vector<Box> res(2, Box{1, 1, 10, 10});
  const auto s = score_sequence(gt, res);
  EXPECT_EQ(s.missing_frames, 2u);
  EXPECT_DOUBLE_EQ(s.curves.success[0], 0.5);
  EXPECT_DOUBLE_EQ(s.curves.precision[50], 0.5);
  EXPECT_THROW(score_sequence(res, gt), Error);  // longer than the ground truth
}

TEST(OtbEval, InvalidGroundTruthFailsSuccessButPassesPrecision) {
  // The toolkit's rule is on its 1-based files: the line "0,5,10,10" (x = -1
  // as a Box) is invalid, "1,5,10,10" (x = 0, the first column) is not.
  std::vector<Box> gt = {{1, 1, 10, 10}, from_otb({0, 5, 10, 10}), {kNaN, 1, 1, 1}, {1, 1, 10, 10}};
  std::vector<Box> res(4, Box{1, 1, 10, 10});
  const auto s = score_sequence(gt, res);
  EXPECT_DOUBLE_EQ(s.overlap[1], -1);
  EXPECT_DOUBLE_EQ(s.center_error[1], -1);
  EXPECT_DOUBLE_EQ(s.curves.success[0], 0.5);
  EXPECT_DOUBLE_EQ(s.curves.precision[0], 1.0);
  const auto first_column = score_sequence({{1, 1, 10, 10}, from_otb({1, 5, 10, 10})}, {{1, 1, 10, 10}, {0, 4, 10, 10}});
  EXPECT_DOUBLE_EQ(first_column.overlap[1], 1.0);
}

TEST(OtbEval, SuccessThresholdIsStrict) {
  // Overlap exactly 0.5: counted for t = 0.45, not for t = 0.5.
  std::vector<Box> gt = {{1, 1, 10, 10}, {1, 1, 10, 10}};
  std::vector<Box> res = {{1, 1, 10, 10}, {1, 1, 10, 5}};
  const auto s = score_sequence(gt, res);
  ASSERT_DOUBLE_EQ(s.overlap[1], 0.5);
  EXPECT_DOUBLE_EQ(s.curves.success[9], 1.0);
  EXPECT_DOUBLE_EQ(s.curves.success[10], 0.5);
}

TEST(OtbEval, AveragesSequenceBySequence) {
  Curves a, b;
  a.success.assign(kSuccessThresholds, 1.0);
  b.success.assign(kSuccessThresholds, 0.0);
  a.precision.assign(kPrecisionThresholds, 0.25);
  b.precision.assign(kPrecisionThresholds, 0.75);
  const Curves m = average_curves({a, b});
  EXPECT_DOUBLE_EQ(m.auc(), 0.5);
  EXPECT_DOUBLE_EQ(m.precision20(), 0.5);
}

// The published numbers: MDNet AUC 0.678 / P@20 0.909, SiamFC 0.587 / 0.772.
TEST(OtbEval, ReproducesPublishedOtb100Scores) {
  ILNET_REQUIRE_SHARED();
  const fs::path data = shared_dir() / "data";
  const auto annotations = load_annotations(data / "otb100");
  ASSERT_EQ(annotations.size(), 100u);
  struct Expected {
    const char* tracker;
    double auc, precision20;
  };
  for (const Expected& e : {Expected{"MDNet", 0.678, 0.909}, Expected{"SiamFC", 0.587, 0.772}}) {
    std::vector<std::string> warnings;
    TrackerResults results{e.tracker, true, {score_result_files(data / "results" / "OTB100" / e.tracker, annotations,
                                                                false, warnings)}};
    const TrackerSummary s = summarize(results, annotations);
    EXPECT_NEAR(s.auc, e.auc, 0.001) << e.tracker;
    EXPECT_NEAR(s.precision20, e.precision20, 0.001) << e.tracker;
  }
}
