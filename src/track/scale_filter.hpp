#pragma once
// A discriminative scale-space filter (DSST, Danelljan et al., BMVC 2014): a
// one-dimensional correlation filter over a pyramid of patches centred on
// the target, each of the target's shape times a^n, resized to one small
// size and described by gradient histograms. It learns online which
// scale's description looks like the target's, so it estimates the target's
// size from how the target's appearance changes with scale, not from the
// object head's scores (which rank sizes within a few percent nearly alike).
#include <opencv2/core.hpp>
#include <vector>

#include "ilnet/box.hpp"

namespace ilnet::track {

struct ScaleFilterParams {
  int scales = 33;               // the pyramid's levels (odd)
  double step = 1.02;            // a: one level's size factor
  double sigma_factor = 0.25;    // the desired response's width: sqrt(scales) x this, in levels
  double learning_rate = 0.025;  // of the running numerator and denominator
  double lambda = 0.01;          // ridge term of the filter
  int max_model_area = 512;      // pixels of the patch each level is resized to
  double min_size = 5.0;         // pixels: the smaller side of the box never below this
  // Learning after a move, the levels the move keeps are reused, shifted;
  // false: all described afresh (the reference its test compares with).
  bool reuse_levels = true;
};

class ScaleFilter {
 public:
  explicit ScaleFilter(const ScaleFilterParams& p = {});

  // Requires a non-empty 8-bit 1- or 3-channel frame and a box of positive
  // size. Learns the target's scale description; the scale factor is 1.
  void init(const cv::Mat& frame, const Box& box);
  bool initialised() const { return !numerator_.empty(); }

  // The scale factor (relative to the first box) whose description best
  // matches at `centre`, searched among the current factor times a^n, then
  // the current factor; with `learn`, the running model then moves toward
  // the description at `centre` at that factor. Requires initialised().
  double track(const cv::Mat& frame, cv::Point2d centre, bool learn);

  double factor() const { return factor_; }
  // The first box's size times the current factor, centred at `centre`.
  Box box_at(cv::Point2d centre) const;

 private:
  // The grey frame about `centre`, covering every level up to `factor`
  // times the largest, and where it lies in the frame.
  cv::Mat grey_about(const cv::Mat& frame, cv::Point2d centre, double factor, cv::Point& origin) const;
  // Column n of `levels` (rows: the description's dimensions) described at
  // `factor` times level n's, for n in [from, to).
  void describe(const cv::Mat& grey, cv::Point2d centre, double factor, int from, int to, cv::Mat& levels) const;
  // The levels windowed and transformed along the levels.
  cv::Mat spectra(const cv::Mat& levels) const;
  // Moves the running model toward these spectra (init: replaces it).
  void learn(const cv::Mat& spectra, bool replace);

  ScaleFilterParams p_;
  cv::Size2d base_;     // the first box's size
  cv::Size model_;      // the patch each level is resized to
  std::vector<double> level_factors_, window_;
  cv::Mat wanted_;      // the desired response's spectrum, 1 x scales, complex
  cv::Mat numerator_;   // dims x scales, complex
  cv::Mat denominator_; // 1 x scales, real
  double factor_ = 1.0, min_factor_ = 0.0, max_factor_ = 0.0;
};

// Gradient histograms of an 8-bit grey patch whose sides are multiples of
// `cell`: per cell 9 unsigned orientation bins, normalised by each of the
// four 2x2-cell blocks around it and clipped at 0.2 (Dalal and Triggs), as
// one row of (rows/cell) x (cols/cell) x 36 floats. Exposed for its test.
cv::Mat gradient_histograms(const cv::Mat& grey, int cell);

}  // namespace ilnet::track
