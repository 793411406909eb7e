#include "box_regressor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "util/cpu_dispatch.hpp"

namespace ilnet::track {

namespace {

// Row i of X X^T from column i on (the upper triangle). Four partial sums a
// row pair, so that the clones vectorise the dot product.
ILNET_CPU_DISPATCH void gram_row(const double* x, int n, int d, int i, double* out) {
  const double* a = x + std::size_t(i) * d;
  for (int j = i; j < n; ++j) {
    const double* b = x + std::size_t(j) * d;
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int k = 0;
    for (; k + 4 <= d; k += 4) {
      s0 += a[k] * b[k], s1 += a[k + 1] * b[k + 1];
      s2 += a[k + 2] * b[k + 2], s3 += a[k + 3] * b[k + 3];
    }
    double sum = (s0 + s1) + (s2 + s3);
    for (; k < d; ++k) sum += a[k] * b[k];
    out[std::size_t(i) * n + j] = sum;
  }
}

}  // namespace

// Rows shared among the OpenMP team; each entry is one thread's sum in a
// fixed order, so the result does not depend on the team size. The lower
// triangle is mirrored afterwards (written in the loop, neighbouring rows'
// threads would share its cache lines). OpenCV's gemm calls the reference
// BLAS here, ~4x slower, and computes both halves.
void row_gram(const double* x, int n, int d, double* out) {
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n; ++i) gram_row(x, n, d, i, out);
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < i; ++j) out[std::size_t(i) * n + j] = out[std::size_t(j) * n + i];
}

BoxOffsets offsets_between(const Box& b, const Box& t) {
  return {(t.center_x() - b.center_x()) / b.w, (t.center_y() - b.center_y()) / b.h, std::log(t.w / b.w),
          std::log(t.h / b.h)};
}

Box apply_offsets(const Box& b, const BoxOffsets& o) {
  const double w = b.w * std::exp(o.dw), h = b.h * std::exp(o.dh);
  const double cx = b.center_x() + o.dx * b.w, cy = b.center_y() + o.dy * b.h;
  return box_at_centre(cx, cy, w, h);
}

void BoxRegressor::fit(const Samples& features, const std::vector<Box>& boxes, const Box& target) {
  weights_.clear();
  const int n = int(boxes.size()), d = features.dim;
  if (n < 8 || int(features.count()) != n || d < 1) return;
  dim_ = d;
  // Centred features and targets; the ridge solved in its dual form
  // (n x n), as there are fewer samples than feature dimensions:
  // W = Xc^T (Xc Xc^T + lambda I)^-1 Yc.
  mean_.assign(d, 0.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k) mean_[k] += features.row(i)[k] / n;
  cv::Mat x(n, d, CV_64F), y(n, 4, CV_64F);
  double y_mean[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    double* xi = x.ptr<double>(i);
    for (int k = 0; k < d; ++k) xi[k] = features.row(i)[k] - mean_[k];
    const BoxOffsets o = offsets_between(boxes[i], target);
    const double v[4] = {o.dx, o.dy, o.dw, o.dh};
    for (int j = 0; j < 4; ++j) y.at<double>(i, j) = v[j], y_mean[j] += v[j] / n;
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 4; ++j) y.at<double>(i, j) -= y_mean[j];
  cv::Mat gram(n, n, CV_64F);
  row_gram(x.ptr<double>(), n, d, gram.ptr<double>());
  // alpha in units of the mean diagonal of Xc^T Xc (= trace / d).
  const double lambda = alpha_ * cv::trace(gram)[0] / d;
  gram += cv::Mat::eye(n, n, CV_64F) * std::max(lambda, 1e-12);
  cv::Mat dual;
  if (!cv::solve(gram, y, dual, cv::DECOMP_CHOLESKY)) return;
  const cv::Mat w = x.t() * dual;  // d x 4
  weights_.assign(w.begin<double>(), w.end<double>());
  for (int j = 0; j < 4; ++j) bias_[j] = y_mean[j];
}

BoxOffsets BoxRegressor::predict(const float* feature, double max_shift, double max_log_scale) const {
  double v[4] = {bias_[0], bias_[1], bias_[2], bias_[3]};
  for (int k = 0; k < dim_; ++k) {
    const double x = feature[k] - mean_[k];
    for (int j = 0; j < 4; ++j) v[j] += x * weights_[std::size_t(k) * 4 + j];
  }
  return {std::clamp(v[0], -max_shift, max_shift), std::clamp(v[1], -max_shift, max_shift),
          std::clamp(v[2], -max_log_scale, max_log_scale), std::clamp(v[3], -max_log_scale, max_log_scale)};
}

}  // namespace ilnet::track
