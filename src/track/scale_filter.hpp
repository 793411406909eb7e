#pragma once
// A discriminative scale-space filter (DSST, Danelljan et al., BMVC 2014): a
// one-dimensional correlation filter over a pyramid of patches centred on
// the target, each of the target's shape times a^n, area-sampled to one
// small size and described by gradient histograms. It learns online which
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
  int max_model_area = 512;      // pixels of the patch each level is sampled to
  double min_size = 5.0;         // pixels: no move takes the smaller side below this (or the first box's)
  // A second filter of the same kind over aspects: levels whose width is
  // times a^(n/2) and height times a^(-n/2), run after the size's.
  bool aspect = false;
  // Learning after a move of whole levels, the levels the move keeps are
  // reused, shifted; false: all described afresh (the reference its test
  // compares with).
  bool reuse_levels = true;
  // The size placed between levels by a parabola through the response's
  // peak and its neighbours. After such a move (most frames) the learning
  // levels are described afresh: up to about 1 ms more a learning frame.
  bool sub_level = true;
};

class ScaleFilter {
 public:
  // Throws Error unless scales is odd, 3-255, step > 1 with step^(scales-1)
  // <= 4, the learning rate in [0, 1], lambda and sigma_factor positive and
  // the model area at least 16 pixels.
  explicit ScaleFilter(const ScaleFilterParams& p = {});
  // Not copied: a copy's learning would write into the other's models.
  ScaleFilter(const ScaleFilter&) = delete;
  ScaleFilter& operator=(const ScaleFilter&) = delete;
  ScaleFilter(ScaleFilter&&) = default;
  ScaleFilter& operator=(ScaleFilter&&) = default;

  // Requires a non-empty 8-bit 1- or 3-channel frame and a box of positive
  // size centred in it, its sides at most twice the frame's (else throws
  // Error). Learns the target's description at the box's size (and aspect).
  void init(const cv::Mat& frame, const Box& box);
  bool initialised() const { return !models_[0].numerator.empty(); }

  // The size whose description best matches at `centre`, searched among the
  // current size times a^n (then, with params.aspect, among that size's
  // aspects times a^n), becomes the current size; with `learn`, each model
  // then moves toward the description at `centre` at the new size. A move
  // of whole levels is taken only where a level matches strictly better
  // than the current size; with params.sub_level the size then moves by up
  // to half a level more toward the better neighbour of the peak (none on
  // a flat response). A move is shortened while it would take the smaller
  // side below min(min_size, the first box's) or a side beyond max(the
  // frame's, the first box's). Requires initialised() and a finite centre
  // (else throws Error); a centre far outside the frame is moved in to
  // where the patches are the same edge pixels.
  cv::Size2d track(const cv::Mat& frame, cv::Point2d centre, bool learn);

  cv::Size2d size() const { return size_; }
  // The current size relative to the first box's, sqrt(w h / (w0 h0)).
  double factor() const { return std::sqrt(size_.area() / base_.area()); }

 private:
  enum Axis { kSize = 0, kAspect = 1 };
  struct Model {
    cv::Mat numerator;    // dims x levels, complex
    cv::Mat denominator;  // 1 x levels, real
  };
  // Level n's size about `size` along `axis`.
  cv::Size2d level_size(Axis axis, cv::Size2d size, int n) const;
  // `size` moved by the factor f along `axis` (the size: both sides times
  // f; the aspect: the width times sqrt(f), the height over it).
  cv::Size2d scaled(Axis axis, cv::Size2d size, double f) const;
  // The integral (CV_64F) of the grey frame about `centre` covering every
  // level of both axes after moves of up to half the pyramid from `size`
  // (its part within the frame), and where it lies.
  cv::Mat integral_about(const cv::Mat& frame, cv::Point2d centre, cv::Size2d size, cv::Point& origin) const;
  // Columns [from, to) of `levels` (rows: the description's dimensions):
  // the levels about `size` along `axis`.
  void describe(const cv::Mat& sum, cv::Point2d centre, Axis axis, cv::Size2d size, int from, int to,
                cv::Mat& levels) const;
  // The levels windowed and transformed along the levels.
  cv::Mat spectra(const cv::Mat& levels) const;
  // Moves `m` toward these spectra (replace: sets it).
  void learn(Model& m, const cv::Mat& spectra, bool replace) const;
  // One axis's step of track().
  void step(const cv::Mat& sum, cv::Point2d at, Axis axis, bool learn_now);
  bool within_limits(cv::Size2d size) const;

  ScaleFilterParams p_;
  cv::Size2d base_, size_;  // the first box's size, the current one
  cv::Size frame_size_;
  cv::Size model_;          // the patch each level is sampled to
  std::vector<double> level_factors_, window_;
  cv::Mat wanted_;          // the desired response's spectrum, 1 x levels, complex
  cv::Mat wanted_rows_;     // wanted_ repeated to the description's rows (built by init())
  Model models_[2];
};

// Gradient histograms of an 8-bit grey patch whose sides are multiples of
// `cell`: per cell 9 unsigned orientation bins, normalised by each of the
// four 2x2-cell blocks around it and clipped at 0.2 (Dalal and Triggs), as
// one row of (rows/cell) x (cols/cell) x 36 floats. Exposed for its test.
cv::Mat gradient_histograms(const cv::Mat& grey, int cell);

// The 8-bit patch of `size` centred at `centre` (both exact, not rounded to
// whole pixels) brought to `out` by area sampling: each output pixel is the
// mean of the grey image over its footprint, read from the image's integral
// `sum` (cv::integral, CV_64F, of an image of at least 1 x 1 pixels), the
// image's edge pixels repeated beyond it. Rounding the crop to whole pixels
// instead would make neighbouring levels of a small target one crop
// (levels 2% apart differ by under a pixel at 20 px) and the choice among
// them hang on the centre's rounding. Exposed for its test.
cv::Mat area_sampled_patch(const cv::Mat& sum, cv::Point2d centre, cv::Size2d size, cv::Size out);

}  // namespace ilnet::track
