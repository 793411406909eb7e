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

double Curves::norm_precision_auc() const {
  double sum = 0;
  for (double v : norm_precision) sum += v;
  return sum / norm_precision.size();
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

namespace {

bool has_nan(const Box& b) { return std::isnan(b.x) || std::isnan(b.y) || std::isnan(b.w) || std::isnan(b.h); }

// The curves from the per-frame measures: overlap > t, errors <= t, over n frames.
void fill_curves(SequenceScore& score, const std::vector<double>& norm_error) {
  const double n = double(score.frames);
  for (int t = 0; t < kSuccessThresholds; ++t) {
    const double thr = success_threshold(t);
    score.curves.success[t] =
        double(std::count_if(score.overlap.begin(), score.overlap.end(), [&](double o) { return o > thr; })) / n;
  }
  for (int t = 0; t < kPrecisionThresholds; ++t)
    score.curves.precision[t] =
        double(std::count_if(score.center_error.begin(), score.center_error.end(), [&](double e) { return e <= t; })) / n;
  for (int t = 0; t < kNormPrecisionThresholds; ++t) {
    const double thr = t / 100.0;
    score.curves.norm_precision[t] =
        double(std::count_if(norm_error.begin(), norm_error.end(), [&](double e) { return e <= thr; })) / n;
  }
}

// Centre distance with both centres divided by the ground truth's size, in
// the order pysot computes it (each 1-based centre divided, then the
// difference), so that distances on a threshold fall the same side of it.
double normalised_center_error(const Box& gt, const Box& r) {
  const double w = gt.w + 1e-16, h = gt.h + 1e-16;
  const double dx = (r.x + 1 + (r.w - 1) / 2) / w - (gt.x + 1 + (gt.w - 1) / 2) / w;
  const double dy = (r.y + 1 + (r.h - 1) / 2) / h - (gt.y + 1 + (gt.h - 1) / 2) / h;
  return std::sqrt(dx * dx + dy * dy);
}

void score_otb(SequenceScore& score, const std::vector<Box>& groundtruth, const std::vector<Box>& result,
               std::vector<double>& norm_error) {
  std::vector<Box> res(result);
  if (!res.empty()) res[0] = groundtruth[0];
  for (std::size_t i = 1; i < res.size(); ++i)
    if (toolkit_invalid_result(res[i])) res[i] = res[i - 1];
  for (std::size_t i = 0; i < groundtruth.size(); ++i) {
    if (toolkit_invalid_groundtruth(groundtruth[i])) {
      score.overlap[i] = -1;
      score.center_error[i] = norm_error[i] = -1;
    } else if (i < res.size()) {
      score.overlap[i] = otb_overlap(groundtruth[i], res[i]);
      score.center_error[i] = otb_center_error(groundtruth[i], res[i]);
      norm_error[i] = normalised_center_error(groundtruth[i], res[i]);
    }  // else: missing line, a failure at every threshold
  }
}

// pysot's rules; absent frames keep overlap -1 and an infinite error: they
// are in the denominator, never in a count.
void score_pysot(SequenceScore& score, const std::vector<Box>& groundtruth, const std::vector<Box>& result,
                 const std::vector<std::uint8_t>& absent, std::vector<double>& norm_error) {
  for (std::size_t i = 0; i < groundtruth.size(); ++i) {
    if (i < absent.size() && absent[i]) continue;
    const Box& gt = groundtruth[i];
    const bool gt_sized = gt.w > 0 && gt.h > 0;  // false for NaN too
    // pysot tests the centre in the file's 1-based coordinates.
    const bool gt_centre_positive = gt.x + 1 + (gt.w - 1) / 2 > 0 && gt.y + 1 + (gt.h - 1) / 2 > 0;
    const bool gt_norm_positive =
        (gt.x + 1 + (gt.w - 1) / 2) / (gt.w + 1e-16) > 0 && (gt.y + 1 + (gt.h - 1) / 2) / (gt.h + 1e-16) > 0;
    const bool have = i < result.size() && !has_nan(result[i]);
    score.overlap[i] = !gt_sized ? -1 : have ? pysot_overlap(gt, result[i]) : 0;
    score.center_error[i] = !gt_centre_positive ? -1 : have ? otb_center_error(gt, result[i]) : score.center_error[i];
    norm_error[i] = !gt_norm_positive ? -1 : have ? normalised_center_error(gt, result[i]) : norm_error[i];
  }
}

}  // namespace

double pysot_overlap(const Box& a, const Box& b) {
  const double iw = std::max(0.0, std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x));
  const double ih = std::max(0.0, std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y));
  const double inter = iw * ih;
  const double v = inter / (a.w * a.h + b.w * b.h - inter);
  return std::isnan(v) ? v : std::clamp(v, 0.0, 1.0);
}

double got10k_iou(const Box& a, const Box& b, int width, int height) {
  // The toolkit clips in the file's 1-based coordinates to [0, width] x [0, height].
  const auto clip = [&](Box r) {
    if (width <= 0 || height <= 0) return r;
    r.x += 1, r.y += 1;
    r.x = std::clamp(r.x, 0.0, double(width));
    r.y = std::clamp(r.y, 0.0, double(height));
    r.w = std::clamp(r.w, 0.0, double(width) - r.x);
    r.h = std::clamp(r.h, 0.0, double(height) - r.y);
    return r;
  };
  const Box p = clip(a), q = clip(b);
  const double iw = std::max(0.0, std::min(p.x + p.w, q.x + q.w) - std::max(p.x, q.x));
  const double ih = std::max(0.0, std::min(p.y + p.h, q.y + q.h) - std::max(p.y, q.y));
  const double inter = iw * ih;
  const double v = inter / (p.w * p.h + q.w * q.h - inter + std::numeric_limits<double>::epsilon());
  return std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 1.0);
}

SequenceScore score_sequence(const std::vector<Box>& groundtruth, const std::vector<Box>& result, const ScoringRules& rules) {
  if (groundtruth.empty()) throw Error("score_sequence: empty ground truth");
  if (result.size() > groundtruth.size()) throw Error("score_sequence: result longer than the ground truth");
  if (!rules.absent.empty() && rules.absent.size() != groundtruth.size())
    throw Error("score_sequence: absence flags and ground truth differ in length");
  const std::size_t n = groundtruth.size();
  SequenceScore score;
  score.frames = n;
  score.missing_frames = n - result.size();
  score.overlap.assign(n, -1.0);
  score.center_error.assign(n, std::numeric_limits<double>::infinity());
  std::vector<double> norm_error(n, std::numeric_limits<double>::infinity());
  if (rules.protocol == Protocol::kOtb) score_otb(score, groundtruth, result, norm_error);
  else score_pysot(score, groundtruth, result, rules.absent, norm_error);
  if (rules.protocol == Protocol::kGot10k)
    for (std::size_t i = 1; i < n; ++i) {
      if (i < rules.absent.size() && rules.absent[i]) continue;
      const bool have = i < result.size() && !has_nan(result[i]);
      score.got_ious.push_back(have ? got10k_iou(result[i], groundtruth[i], rules.width, rules.height) : 0.0);
    }
  fill_curves(score, norm_error);
  return score;
}

std::optional<Got10kMeasures> got10k_measures(const std::vector<const SequenceScore*>& scores) {
  Got10kMeasures m;
  double sum = 0, above50 = 0, above75 = 0;
  for (const auto* s : scores)
    for (double iou : s->got_ious) sum += iou, above50 += iou > 0.5, above75 += iou > 0.75, ++m.frames;
  if (!m.frames) return std::nullopt;
  m.ao = sum / m.frames, m.sr50 = above50 / m.frames, m.sr75 = above75 / m.frames;
  return m;
}

Curves average_curves(const std::vector<Curves>& curves) {
  if (curves.empty()) throw Error("average_curves: no curves");
  Curves mean;
  for (const auto& c : curves) {
    for (int t = 0; t < kSuccessThresholds; ++t) mean.success[t] += c.success[t] / curves.size();
    for (int t = 0; t < kPrecisionThresholds; ++t) mean.precision[t] += c.precision[t] / curves.size();
    for (int t = 0; t < kNormPrecisionThresholds; ++t) mean.norm_precision[t] += c.norm_precision[t] / curves.size();
  }
  return mean;
}

}  // namespace ilnet
