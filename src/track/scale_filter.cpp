// DSST's scale filter (scale_filter.hpp): Danelljan, Haeger, Khan and
// Felsberg, "Accurate Scale Estimation for Robust Visual Tracking", BMVC 2014,
// Section 3 (the one-dimensional filter over scales, its running update).
#include "scale_filter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ilnet/error.hpp"

namespace ilnet::track {
namespace {

constexpr int kBins = 9;
constexpr int kCell = 4;
constexpr float kClip = 0.2f;

// The patch of `size` centred at `centre`, the frame's edge pixels repeated
// beyond it, resized to `out`.
cv::Mat patch(const cv::Mat& grey, cv::Point2d centre, cv::Size2d size, cv::Size out) {
  const int w = std::max(1, int(std::lround(size.width))), h = std::max(1, int(std::lround(size.height)));
  const int x0 = int(std::floor(centre.x - w / 2.0)), y0 = int(std::floor(centre.y - h / 2.0));
  const cv::Rect want(x0, y0, w, h), inside = want & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat crop;
  if (inside == want) {
    crop = grey(want);
  } else if (inside.area() == 0) {  // wholly outside: the nearest edge pixel
    const int x = std::clamp(x0 + w / 2, 0, grey.cols - 1), y = std::clamp(y0 + h / 2, 0, grey.rows - 1);
    crop = cv::Mat(h, w, CV_8U, cv::Scalar(grey.at<uchar>(y, x)));
  } else {
    cv::copyMakeBorder(grey(inside), crop, inside.y - y0, want.br().y - inside.br().y, inside.x - x0,
                       want.br().x - inside.br().x, cv::BORDER_REPLICATE);
  }
  cv::Mat resized;
  const bool shrink = crop.cols > out.width || crop.rows > out.height;
  cv::resize(crop, resized, out, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return resized;
}

}  // namespace

cv::Mat gradient_histograms(const cv::Mat& grey, int cell) {
  if (grey.type() != CV_8U || cell < 1 || grey.cols % cell || grey.rows % cell || grey.empty())
    throw Error("gradient_histograms: needs an 8-bit grey patch whose sides are multiples of the cell");
  const int nx = grey.cols / cell, ny = grey.rows / cell;
  std::vector<float> hist(std::size_t(nx) * ny * kBins, 0.f);
  for (int y = 0; y < grey.rows; ++y) {
    const uchar* up = grey.ptr<uchar>(std::max(0, y - 1));
    const uchar* down = grey.ptr<uchar>(std::min(grey.rows - 1, y + 1));
    const uchar* row = grey.ptr<uchar>(y);
    for (int x = 0; x < grey.cols; ++x) {
      const float gx = float(row[std::min(grey.cols - 1, x + 1)]) - float(row[std::max(0, x - 1)]);
      const float gy = float(down[x]) - float(up[x]);
      const float magnitude = std::sqrt(gx * gx + gy * gy);
      if (magnitude == 0.f) continue;
      float degrees = cv::fastAtan2(gy, gx);  // within 0.3 degrees; unsigned orientation in [0, 180)
      if (degrees >= 180.f) degrees -= 180.f;
      if (degrees >= 180.f) degrees = 0.f;
      const float at = degrees / 180.f * kBins - 0.5f;  // bin centres at (k + 0.5) 20 degrees
      const int low = int(std::floor(at));
      const float upper_share = at - float(low);
      float* h = &hist[(std::size_t(y / cell) * nx + x / cell) * kBins];
      h[(low + kBins) % kBins] += magnitude * (1.f - upper_share);
      h[(low + 1) % kBins] += magnitude * upper_share;
    }
  }
  std::vector<float> energy(std::size_t(nx) * ny, 0.f);
  for (std::size_t c = 0; c < energy.size(); ++c)
    for (int b = 0; b < kBins; ++b) energy[c] += hist[c * kBins + b] * hist[c * kBins + b];
  auto at = [&](int i, int j) { return energy[std::size_t(std::clamp(i, 0, ny - 1)) * nx + std::clamp(j, 0, nx - 1)]; };
  cv::Mat out(1, nx * ny * 4 * kBins, CV_32F);
  float* o = out.ptr<float>();
  for (int i = 0; i < ny; ++i)
    for (int j = 0; j < nx; ++j) {
      const float* h = &hist[(std::size_t(i) * nx + j) * kBins];
      for (int di = -1; di <= 0; ++di)
        for (int dj = -1; dj <= 0; ++dj) {
          const float block = at(i + di, j + dj) + at(i + di + 1, j + dj) + at(i + di, j + dj + 1) +
                              at(i + di + 1, j + dj + 1);
          const float scale = 1.f / std::sqrt(block + 1e-6f);
          for (int b = 0; b < kBins; ++b) *o++ = std::min(h[b] * scale, kClip);
        }
    }
  return out;
}

ScaleFilter::ScaleFilter(const ScaleFilterParams& p) : p_(p) {
  if (p_.scales < 3 || p_.scales % 2 == 0) throw Error("scale filter: scales must be odd and at least 3");
  if (!(p_.step > 1.0)) throw Error("scale filter: step must exceed 1");
  const int mid = p_.scales / 2;
  const double sigma = std::sqrt(double(p_.scales)) * p_.sigma_factor;
  cv::Mat wanted(1, p_.scales, CV_32F);
  for (int n = 0; n < p_.scales; ++n) {
    level_factors_.push_back(std::pow(p_.step, n - mid));
    window_.push_back(0.5 - 0.5 * std::cos(2 * CV_PI * (n + 1) / (p_.scales + 1)));  // Hann, no zero ends
    wanted.at<float>(n) = float(std::exp(-0.5 * (n - mid) * (n - mid) / (sigma * sigma)));
  }
  cv::dft(wanted, wanted_, cv::DFT_COMPLEX_OUTPUT);
}

cv::Mat ScaleFilter::grey_about(const cv::Mat& frame, cv::Point2d centre, double factor, cv::Point& origin) const {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw Error("scale filter: needs a non-empty 8-bit 1- or 3-channel frame");
  const double f = factor * level_factors_.back();
  const double w = base_.width * f + 4, h = base_.height * f + 4;  // the rounding of patch()'s corners
  const cv::Rect want(int(std::floor(centre.x - w / 2)), int(std::floor(centre.y - h / 2)), int(std::ceil(w)),
                      int(std::ceil(h)));
  cv::Rect region = want & cv::Rect(0, 0, frame.cols, frame.rows);
  if (region.area() == 0) {  // wholly outside: the nearest pixel stands for all
    const int x = std::clamp(int(centre.x), 0, frame.cols - 1), y = std::clamp(int(centre.y), 0, frame.rows - 1);
    region = cv::Rect(x, y, 1, 1);
  }
  origin = region.tl();
  if (frame.channels() == 1) return frame(region);
  cv::Mat grey;
  cv::cvtColor(frame(region), grey, cv::COLOR_BGR2GRAY);
  return grey;
}

void ScaleFilter::describe(const cv::Mat& grey, cv::Point2d centre, double factor, int from, int to,
                           cv::Mat& levels) const {
  for (int n = from; n < to; ++n) {
    const double f = factor * level_factors_[n];
    const cv::Mat d = gradient_histograms(patch(grey, centre, {base_.width * f, base_.height * f}, model_), kCell);
    if (levels.empty()) levels.create(d.cols, p_.scales, CV_32F);
    for (int i = 0; i < d.cols; ++i) levels.at<float>(i, n) = d.at<float>(i);
  }
}

cv::Mat ScaleFilter::spectra(const cv::Mat& levels) const {
  cv::Mat windowed = levels.clone();
  for (int n = 0; n < p_.scales; ++n) windowed.col(n) *= window_[n];
  cv::Mat out;
  cv::dft(windowed, out, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  return out;
}

void ScaleFilter::learn(const cv::Mat& f, bool replace) {
  cv::Mat num, power, den;
  cv::mulSpectrums(cv::repeat(wanted_, f.rows, 1), f, num, cv::DFT_ROWS, true);
  cv::mulSpectrums(f, f, power, cv::DFT_ROWS, true);
  cv::reduce(power, den, 0, cv::REDUCE_SUM);
  if (replace) {
    numerator_ = num, denominator_ = den;
    return;
  }
  const double r = p_.learning_rate;
  cv::addWeighted(numerator_, 1 - r, num, r, 0, numerator_);
  cv::addWeighted(denominator_, 1 - r, den, r, 0, denominator_);
}

void ScaleFilter::init(const cv::Mat& frame, const Box& box) {
  if (!box.valid()) throw Error("scale filter: init() needs a box of positive size");
  base_ = {box.w, box.h};
  const double shrink = std::min(1.0, std::sqrt(p_.max_model_area / box.area()));
  auto side = [&](double s) { return std::max(2 * kCell, int(std::lround(s * shrink / kCell)) * kCell); };
  model_ = {side(box.w), side(box.h)};
  factor_ = 1.0;
  const double lg = std::log(p_.step);
  min_factor_ = std::pow(p_.step, std::ceil(std::log(p_.min_size / std::min(box.w, box.h)) / lg));
  max_factor_ = std::pow(p_.step, std::floor(std::log(std::min(frame.cols / box.w, frame.rows / box.h)) / lg));
  min_factor_ = std::min(min_factor_, 1.0), max_factor_ = std::max(max_factor_, 1.0);
  const cv::Point2d centre(box.center_x(), box.center_y());
  cv::Point origin;
  const cv::Mat grey = grey_about(frame, centre, 1.0, origin);
  cv::Mat levels;
  describe(grey, centre - cv::Point2d(origin), 1.0, 0, p_.scales, levels);
  learn(spectra(levels), true);
}

double ScaleFilter::track(const cv::Mat& frame, cv::Point2d centre, bool learn_now) {
  if (!initialised()) throw Error("scale filter: track() before init()");
  const double before = factor_;
  cv::Point origin;
  // Large enough for the levels after a move of up to half the pyramid.
  const cv::Mat grey = grey_about(frame, centre, before * level_factors_.back(), origin);
  const cv::Point2d at = centre - cv::Point2d(origin);
  cv::Mat levels;
  describe(grey, at, before, 0, p_.scales, levels);
  cv::Mat product, summed;
  cv::mulSpectrums(numerator_, spectra(levels), product, cv::DFT_ROWS, false);
  cv::reduce(product, summed, 0, cv::REDUCE_SUM);
  std::vector<cv::Mat> den_parts;
  cv::split(denominator_, den_parts);  // the power is real: its first channel
  cv::Mat den = den_parts[0] + p_.lambda, parts[2];
  cv::split(summed, parts);
  parts[0] /= den, parts[1] /= den;
  cv::merge(parts, 2, summed);
  cv::Mat response;
  cv::dft(summed, response, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT);
  cv::Mat real[2];
  cv::split(response, real);
  cv::Point best;
  cv::minMaxLoc(real[0], nullptr, nullptr, nullptr, &best);
  const int mid = p_.scales / 2;
  factor_ = std::clamp(before * level_factors_[best.x], min_factor_, max_factor_);
  if (!learn_now) return factor_;
  // The levels at the new factor: those the move keeps are the old ones
  // shifted by the move (a factor clamped to its limits: all new).
  const int shift = best.x - mid;
  cv::Mat moved;
  if (p_.reuse_levels && factor_ == before * level_factors_[best.x]) {
    moved.create(levels.rows, levels.cols, CV_32F);
    const int keep_from = std::max(0, -shift), keep_to = std::min(p_.scales, p_.scales - shift);
    levels.colRange(keep_from + shift, keep_to + shift).copyTo(moved.colRange(keep_from, keep_to));
    describe(grey, at, factor_, 0, keep_from, moved);
    describe(grey, at, factor_, keep_to, p_.scales, moved);
  } else {
    describe(grey, at, factor_, 0, p_.scales, moved);
  }
  learn(spectra(moved), false);
  return factor_;
}

Box ScaleFilter::box_at(cv::Point2d centre) const {
  return box_at_centre(centre.x, centre.y, base_.width * factor_, base_.height * factor_);
}

}  // namespace ilnet::track
