#pragma once
// One-Pass Evaluation scoring as each benchmark's own toolkit does it.
//
// Protocol::kOtb, exactly as the OTB toolkit's calcSeqErrRobust and perfPlot
// (OTB, UAV123, VOT's one-pass):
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
//
// Protocol::kPysot, as pysot-toolkit's OPEBenchmark scores LaSOT (and
// TrackingNet's server, the same measures):
// - frames the dataset marks absent are left out of the counts but stay in
//   the denominator (the toolkit's n_frame), so they count as failures;
// - overlap is continuous (right = x + w), clipped to [0, 1]; a ground-truth
//   box with w or h <= 0 (or NaN) scores overlap -1; a NaN result or a
//   missing line fails every threshold; frame 1 is scored as written;
// - centre error as OTB's; a ground-truth centre at or left/above the
//   file's origin (<= 0 in 1-based coordinates) scores -1 (a pass);
// - normalised precision: both centres divided by the ground truth's (w, h),
//   fraction with distance <= t for t = 0, 0.01, ..., 0.5; its AUC (the
//   LaSOT paper's ranking) is the mean of those 51 values.
//
// Protocol::kGot10k, as got10k-toolkit's experiment report: the IoU of frames
// 2..N where the target is visible (cover > 0, not absent), both boxes
// clipped to the frame when its size is known, continuous overlap, a missing
// or NaN result 0; AO = mean IoU over all such frames of all sequences (not
// sequence by sequence), SR@t = fraction with IoU > t. The curves are those
// of kPysot.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ilnet/box.hpp"

namespace ilnet {

constexpr int kSuccessThresholds = 21;    // 0:0.05:1
constexpr int kPrecisionThresholds = 51;  // 0:1:50
constexpr int kPrecisionReportPx = 20;
constexpr int kNormPrecisionThresholds = 51;  // 0:0.01:0.5

enum class Protocol { kOtb, kPysot, kGot10k };

struct ScoringRules {
  Protocol protocol = Protocol::kOtb;
  std::vector<std::uint8_t> absent;  // kPysot, kGot10k: 1 for frames left out (empty: none)
  int width = 0, height = 0;         // kGot10k: the frame size boxes are clipped to (0: unknown)
};

double success_threshold(int i);  // i / 20

struct Curves {
  std::vector<double> success = std::vector<double>(kSuccessThresholds, 0.0);
  std::vector<double> precision = std::vector<double>(kPrecisionThresholds, 0.0);
  std::vector<double> norm_precision = std::vector<double>(kNormPrecisionThresholds, 0.0);
  double auc() const;
  double precision20() const { return precision[kPrecisionReportPx]; }
  double norm_precision_auc() const;  // mean of norm_precision
};

struct SequenceScore {
  Curves curves;
  std::size_t frames = 0;          // ground-truth frames scored
  std::size_t missing_frames = 0;  // result lines missing (scored as failures)
  std::vector<double> overlap;     // per frame, -1 where the ground truth is invalid or the result missing
  std::vector<double> center_error;
  // kGot10k: the IoU of each frame the toolkit scores; empty otherwise.
  std::vector<double> got_ious;
};

// Pixel-inclusive OTB overlap of two file-coordinate boxes.
double otb_overlap(const Box& a, const Box& b);
// Distance between OTB centres.
double otb_center_error(const Box& a, const Box& b);

// Continuous IoU as pysot's overlap_ratio (clipped to [0, 1]; NaN stays NaN).
double pysot_overlap(const Box& a, const Box& b);
// got10k-toolkit's rect_iou: both boxes first clipped to a width x height
// frame (file coordinates: [0, width]) when width > 0.
double got10k_iou(const Box& a, const Box& b, int width, int height);

// Requires: groundtruth not empty; result not longer than groundtruth (callers
// report that as an error); rules.absent empty or one flag a frame. A shorter
// result is scored with failures.
SequenceScore score_sequence(const std::vector<Box>& groundtruth, const std::vector<Box>& result,
                             const ScoringRules& rules = {});

// GOT-10k's dataset measures over the frames of `scores` (their got_ious,
// all sequences pooled). Empty when no frame is scored.
struct Got10kMeasures {
  double ao = 0, sr50 = 0, sr75 = 0;
  std::size_t frames = 0;
};
std::optional<Got10kMeasures> got10k_measures(const std::vector<const SequenceScore*>& scores);

// Mean of the curves, sequence by sequence. Requires: at least one.
Curves average_curves(const std::vector<Curves>& curves);

}  // namespace ilnet
