#pragma once
// One-Pass Evaluation scoring, exactly as the OTB toolkit's calcSeqErrRobust
// and perfPlot do it.
//
// - Boxes are 0-based (box.hpp; the toolkit reads 1-based files, and both
//   measures below are the same in either), overlap is pixel-inclusive
//   (right = x + w - 1) and the centre is (x + (w-1)/2, y + (h-1)/2).
// - Frame 1 of a result is set to the ground truth; a NaN box or one with
//   w <= 0 or h <= 0 is replaced by the previous frame's result; a missing
//   result line is a failure at every threshold.
// - A ground-truth box with any value <= 0 in its file (x or y <= -1 here,
//   w or h <= 0) or NaN stays in the denominator
//   with overlap -1 (fails every success threshold) and centre error -1
//   (passes every precision threshold).
// - Success: fraction of frames with overlap > t, t = 0, 0.05, ..., 1; AUC is
//   the mean of those 21 values. Precision: fraction with centre error <= t,
//   t = 0..50 px; reported at 20 px.
// - Over several sequences the curves are averaged sequence by sequence.
#include <map>
#include <string>
#include <vector>

#include "ilnet/box.hpp"

namespace ilnet {

constexpr int kSuccessThresholds = 21;    // 0:0.05:1
constexpr int kPrecisionThresholds = 51;  // 0:1:50
constexpr int kPrecisionReportPx = 20;

double success_threshold(int i);  // i / 20

struct Curves {
  std::vector<double> success = std::vector<double>(kSuccessThresholds, 0.0);
  std::vector<double> precision = std::vector<double>(kPrecisionThresholds, 0.0);
  double auc() const;
  double precision20() const { return precision[kPrecisionReportPx]; }
};

struct SequenceScore {
  Curves curves;
  std::size_t frames = 0;          // ground-truth frames scored
  std::size_t missing_frames = 0;  // result lines missing (scored as failures)
  std::vector<double> overlap;     // per frame, -1 where the ground truth is invalid or the result missing
  std::vector<double> center_error;
};

// Pixel-inclusive OTB overlap of two file-coordinate boxes.
double otb_overlap(const Box& a, const Box& b);
// Distance between OTB centres.
double otb_center_error(const Box& a, const Box& b);

// Requires: groundtruth not empty; result not longer than groundtruth (callers
// report that as an error). A shorter result is scored with failures.
SequenceScore score_sequence(const std::vector<Box>& groundtruth, const std::vector<Box>& result);

// Mean of the curves, sequence by sequence. Requires: at least one.
Curves average_curves(const std::vector<Curves>& curves);

}  // namespace ilnet
