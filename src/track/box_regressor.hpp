#pragma once
// Bounding-box regression (MDNet's, after R-CNN): a ridge regressor from a
// patch's feature to the offsets that carry its box onto the target,
// trained on the first frame's samples and applied to the final box of each
// located frame.
#include <vector>

#include "ilnet/box.hpp"
#include "sample_store.hpp"

namespace ilnet::track {

// Offsets of a box b towards a target t: ((tx - bx) / bw, (ty - by) / bh,
// log(tw / bw), log(th / bh)), centres x, y.
struct BoxOffsets {
  double dx = 0, dy = 0, dw = 0, dh = 0;
};
BoxOffsets offsets_between(const Box& box, const Box& target);
Box apply_offsets(const Box& box, const BoxOffsets& o);

// out = X X^T for the n rows of X (n x d, row-major, doubles): the Gram
// matrix of the regressor's dual form, n x n row-major, symmetric by
// construction. Requires n, d >= 0 and room for n * n doubles in out. Runs
// on the calling thread's OpenMP team; the same bits for any team size.
void row_gram(const double* x, int n, int d, double* out);

class BoxRegressor {
 public:
  // alpha: the ridge penalty, in units of the mean diagonal of the centred
  // features' X^T X (so that it means the same for any feature scale,
  // dimension and sample count).
  explicit BoxRegressor(double alpha = 1.0) : alpha_(alpha) {}

  // Fits the offsets of `boxes` (rows of `features`, in order) towards
  // `target`. Requires features.count() == boxes.size(). With fewer than 8
  // samples it stays untrained.
  void fit(const Samples& features, const std::vector<Box>& boxes, const Box& target);
  bool trained() const { return !weights_.empty(); }
  void reset() { weights_.clear(); }

  // The predicted offsets of a box with this feature (dim floats), each
  // clamped to +-max_shift (dx, dy) and +-max_log_scale (dw, dh).
  // Requires trained().
  BoxOffsets predict(const float* feature, double max_shift, double max_log_scale) const;

 private:
  double alpha_;
  int dim_ = 0;
  std::vector<double> mean_;     // feature mean of the training set
  std::vector<double> weights_;  // dim x 4, row-major
  double bias_[4] = {0, 0, 0, 0};
};

}  // namespace ilnet::track
