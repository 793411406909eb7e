// OTB one-pass evaluation (see otb_eval.hpp for the rules).
#include "ilnet/otb_eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ilnet/error.hpp"

namespace ilnet {

double success_threshold(int i) { return i * 0.05; }

double Curves::auc() const {
  double sum = 0;
  for (double v : success) sum += v;
  return sum / success.size();
}

double otb_overlap(const Box& a, const Box& b) {
  const double a_right = a.x + a.w - 1, a_bottom = a.y + a.h - 1;
  const double b_right = b.x + b.w - 1, b_bottom = b.y + b.h - 1;
  const double iw = std::max(0.0, std::min(a_right, b_right) - std::max(a.x, b.x) + 1);
  const double ih = std::max(0.0, std::min(a_bottom, b_bottom) - std::max(a.y, b.y) + 1);
  const double inter = iw * ih;
  return inter / (a.w * a.h + b.w * b.h - inter);
}

double otb_center_error(const Box& a, const Box& b) {
  const double dx = (a.x + (a.w - 1) / 2) - (b.x + (b.w - 1) / 2);
  const double dy = (a.y + (a.h - 1) / 2) - (b.y + (b.h - 1) / 2);
  return std::sqrt(dx * dx + dy * dy);
}

static bool toolkit_invalid_result(const Box& b) {
  return std::isnan(b.x) || std::isnan(b.y) || std::isnan(b.w) || std::isnan(b.h) || b.w <= 0 || b.h <= 0;
}

// The toolkit skips a ground-truth row with a coordinate <= 0 in its 1-based
// files: x or y <= -1 here, or a size <= 0.
static bool toolkit_invalid_groundtruth(const Box& b) {
  for (double v : {b.x + 1, b.y + 1, b.w, b.h})
    if (std::isnan(v) || v <= 0) return true;
  return false;
}

SequenceScore score_sequence(const std::vector<Box>& groundtruth, const std::vector<Box>& result) {
  if (groundtruth.empty()) throw Error("score_sequence: empty ground truth");
  if (result.size() > groundtruth.size()) throw Error("score_sequence: result longer than the ground truth");
  const std::size_t n = groundtruth.size();
  SequenceScore score;
  score.frames = n;
  score.missing_frames = n - result.size();
  score.overlap.assign(n, -1.0);
  score.center_error.assign(n, std::numeric_limits<double>::infinity());

  std::vector<Box> res(result);
  if (!res.empty()) res[0] = groundtruth[0];
  for (std::size_t i = 1; i < res.size(); ++i)
    if (toolkit_invalid_result(res[i])) res[i] = res[i - 1];

  for (std::size_t i = 0; i < n; ++i) {
    if (toolkit_invalid_groundtruth(groundtruth[i])) {
      score.overlap[i] = -1;
      score.center_error[i] = -1;
    } else if (i < res.size()) {
      score.overlap[i] = otb_overlap(groundtruth[i], res[i]);
      score.center_error[i] = otb_center_error(groundtruth[i], res[i]);
    }  // else: missing line, a failure at every threshold
  }

  for (int t = 0; t < kSuccessThresholds; ++t) {
    const double thr = success_threshold(t);
    score.curves.success[t] =
        double(std::count_if(score.overlap.begin(), score.overlap.end(), [&](double o) { return o > thr; })) / n;
  }
  for (int t = 0; t < kPrecisionThresholds; ++t)
    score.curves.precision[t] = double(std::count_if(score.center_error.begin(), score.center_error.end(),
                                                     [&](double e) { return e <= t; })) /
                                n;
  return score;
}

Curves average_curves(const std::vector<Curves>& curves) {
  if (curves.empty()) throw Error("average_curves: no curves");
  Curves mean;
  for (const auto& c : curves) {
    for (int t = 0; t < kSuccessThresholds; ++t) mean.success[t] += c.success[t] / curves.size();
    for (int t = 0; t < kPrecisionThresholds; ++t) mean.precision[t] += c.precision[t] / curves.size();
  }
  return mean;
}

}  // namespace ilnet
