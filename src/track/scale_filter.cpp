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

void check_frame(const cv::Mat& frame) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw Error("scale filter: needs a non-empty 8-bit 1- or 3-channel frame");
}

}  // namespace

cv::Mat area_sampled_patch(const cv::Mat& sum, cv::Point2d centre, cv::Size2d size, cv::Size out) {
  if (sum.type() != CV_64F || sum.rows < 2 || sum.cols < 2 || out.width < 1 || out.height < 1 ||
      !(size.width > 0) || !(size.height > 0) || !std::isfinite(size.width) || !std::isfinite(size.height) ||
      !std::isfinite(centre.x) || !std::isfinite(centre.y))
    throw Error("area_sampled_patch: needs a CV_64F integral of at least 1 x 1 pixels, a finite centre, a finite "
                "positive size and a positive output size");
  const double left = centre.x - size.width / 2, top = centre.y - size.height / 2;
  const double pixel_w = size.width / out.width, pixel_h = size.height / out.height;
  // The integral is bilinear within each pixel, so it is read exactly
  // there; beyond the image, the edge pixels' bilinear pieces continued are
  // the integral of those pixels repeated.
  auto cell = [](double v, int n, double& fraction) {
    const int i = std::clamp(int(std::floor(v)), 0, n - 2);
    fraction = v - i;
    return i;
  };
  std::vector<int> xs(out.width + 1);
  std::vector<double> fxs(out.width + 1);
  for (int i = 0; i <= out.width; ++i) xs[i] = cell(left + i * pixel_w, sum.cols, fxs[i]);
  cv::Mat corners(out.height + 1, out.width + 1, CV_64F);
  for (int j = 0; j <= out.height; ++j) {
    double fy;
    const int y = cell(top + j * pixel_h, sum.rows, fy);
    const double *r0 = sum.ptr<double>(y), *r1 = sum.ptr<double>(y + 1);
    double* c = corners.ptr<double>(j);
    for (int i = 0; i <= out.width; ++i) {
      const int x = xs[i];
      const double fx = fxs[i];
      c[i] = (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
    }
  }
  cv::Mat grey(out, CV_8U);
  const double area = pixel_w * pixel_h;
  for (int j = 0; j < out.height; ++j) {
    const double *c0 = corners.ptr<double>(j), *c1 = corners.ptr<double>(j + 1);
    uchar* g = grey.ptr<uchar>(j);
    for (int i = 0; i < out.width; ++i) g[i] = cv::saturate_cast<uchar>((c1[i + 1] - c1[i] - c0[i + 1] + c0[i]) / area);
  }
  return grey;
}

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
  if (p_.scales < 3 || p_.scales % 2 == 0 || p_.scales > 255)
    throw Error("scale filter: scales must be odd, from 3 to 255");
  // The largest level's reach (a^(2 mid), integral_about()) stays a few
  // times the box, which keeps the pixel arithmetic small.
  if (!(p_.step > 1.0) || !(std::pow(p_.step, p_.scales - 1) <= 4.0))
    throw Error("scale filter: step must exceed 1, and step^(scales - 1) be at most 4");
  if (!(p_.learning_rate >= 0 && p_.learning_rate <= 1)) throw Error("scale filter: learning rate must be in [0, 1]");
  if (!(p_.lambda > 0) || !(p_.sigma_factor > 0)) throw Error("scale filter: lambda and sigma factor must be positive");
  if (p_.max_model_area < 16) throw Error("scale filter: the model area must be at least 16 pixels");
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

cv::Size2d ScaleFilter::level_size(Axis axis, cv::Size2d size, int n) const {
  return scaled(axis, size, level_factors_[n]);
}

cv::Size2d ScaleFilter::scaled(Axis axis, cv::Size2d size, double f) const {
  if (axis == kSize) return {size.width * f, size.height * f};
  const double half = std::sqrt(f);
  return {size.width * half, size.height / half};
}

cv::Mat ScaleFilter::integral_about(const cv::Mat& frame, cv::Point2d centre, cv::Size2d size,
                                    cv::Point& origin) const {
  // A move of the size (up to a^mid) and then of the aspect (up to a^(mid/2)
  // a side), each level up to as far again: a^(2 mid) covers all.
  const double f = level_factors_.back() * level_factors_.back();
  const double w = size.width * f + 4, h = size.height * f + 4;  // and two pixels' margin a side
  const cv::Rect want(int(std::floor(centre.x - w / 2)), int(std::floor(centre.y - h / 2)), int(std::ceil(w)),
                      int(std::ceil(h)));
  // Only the part within the frame, at least its nearest row or column of
  // pixels where the levels lie wholly beyond it on a side:
  // area_sampled_patch() repeats the part's edge.
  auto span = [](int from, int to, int n) {
    const int lo = std::clamp(from, 0, n - 1);
    return std::make_pair(lo, std::clamp(to, lo + 1, n));
  };
  const auto [x0, x1] = span(want.x, want.br().x, frame.cols);
  const auto [y0, y1] = span(want.y, want.br().y, frame.rows);
  const cv::Rect region(x0, y0, x1 - x0, y1 - y0);
  origin = region.tl();
  cv::Mat grey = frame(region), sum;
  if (frame.channels() != 1) cv::cvtColor(frame(region), grey, cv::COLOR_BGR2GRAY);
  cv::integral(grey, sum, CV_64F);
  return sum;
}

void ScaleFilter::describe(const cv::Mat& sum, cv::Point2d centre, Axis axis, cv::Size2d size, int from, int to,
                           cv::Mat& levels) const {
  for (int n = from; n < to; ++n) {
    const cv::Mat d = gradient_histograms(area_sampled_patch(sum, centre, level_size(axis, size, n), model_), kCell);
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

void ScaleFilter::learn(Model& m, const cv::Mat& f, bool replace) const {
  cv::Mat num, power, den;
  cv::mulSpectrums(wanted_rows_, f, num, cv::DFT_ROWS, true);
  cv::mulSpectrums(f, f, power, cv::DFT_ROWS, true);
  cv::reduce(power, den, 0, cv::REDUCE_SUM);
  cv::extractChannel(den, den, 0);  // |F|^2 summed: real
  if (replace) {
    m.numerator = num, m.denominator = den;
    return;
  }
  const double r = p_.learning_rate;
  cv::addWeighted(m.numerator, 1 - r, num, r, 0, m.numerator);
  cv::addWeighted(m.denominator, 1 - r, den, r, 0, m.denominator);
}

bool ScaleFilter::within_limits(cv::Size2d s) const {
  return std::min(s.width, s.height) >= std::min(p_.min_size, std::min(base_.width, base_.height)) &&
         s.width <= std::max<double>(frame_size_.width, base_.width) &&
         s.height <= std::max<double>(frame_size_.height, base_.height);
}

void ScaleFilter::init(const cv::Mat& frame, const Box& box) {
  if (!box.valid()) throw Error("scale filter: init() needs a box of positive size");
  check_frame(frame);
  const cv::Point2d centre(box.center_x(), box.center_y());
  if (centre.x < 0 || centre.y < 0 || centre.x > frame.cols || centre.y > frame.rows || box.w > 2.0 * frame.cols ||
      box.h > 2.0 * frame.rows)
    throw Error("scale filter: init() needs a box centred in the frame, at most twice its size");
  base_ = size_ = {box.w, box.h};
  frame_size_ = frame.size();
  const double shrink = std::min(1.0, std::sqrt(p_.max_model_area / box.area()));
  auto side = [&](double s) { return std::max(2 * kCell, int(std::lround(s * shrink / kCell)) * kCell); };
  model_ = {side(box.w), side(box.h)};
  cv::Point origin;
  const cv::Mat sum = integral_about(frame, centre, size_, origin);
  for (Axis axis : {kSize, kAspect}) {
    if (axis == kAspect && !p_.aspect) break;
    cv::Mat levels;
    describe(sum, centre - cv::Point2d(origin), axis, size_, 0, p_.scales, levels);
    wanted_rows_ = cv::repeat(wanted_, levels.rows, 1);  // the description's rows are fixed from here
    learn(models_[axis], spectra(levels), true);
  }
}

void ScaleFilter::step(const cv::Mat& sum, cv::Point2d at, Axis axis, bool learn_now) {
  Model& m = models_[axis];
  const cv::Size2d before = size_;
  cv::Mat levels;
  describe(sum, at, axis, before, 0, p_.scales, levels);
  cv::Mat product, summed;
  cv::mulSpectrums(m.numerator, spectra(levels), product, cv::DFT_ROWS, false);
  cv::reduce(product, summed, 0, cv::REDUCE_SUM);
  const cv::Mat den = m.denominator + p_.lambda;
  cv::Mat parts[2];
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
  // No level matching better than the current size (a featureless patch
  // answers 0 everywhere): no move.
  if (real[0].at<float>(best.x) <= real[0].at<float>(mid)) best.x = mid;
  int shift = best.x - mid;  // toward no move while the move leaves the limits
  while (shift != 0 && !within_limits(level_size(axis, before, mid + shift))) shift += shift > 0 ? -1 : 1;
  size_ = level_size(axis, before, mid + shift);
  // A parabola through the peak and its neighbours places the size between
  // levels (half a level at most either way).
  double fraction = 0;
  const int peak = mid + shift;
  if (p_.sub_level && peak == best.x && peak > 0 && peak < p_.scales - 1) {
    const float l = real[0].at<float>(peak - 1), c = real[0].at<float>(peak), r = real[0].at<float>(peak + 1);
    const double curvature = l - 2.0 * c + r;
    if (curvature < 0) fraction = std::clamp(0.5 * (l - r) / curvature, -0.5, 0.5);
    const cv::Size2d between = scaled(axis, before, std::pow(p_.step, shift + fraction));
    if (within_limits(between)) size_ = between;
    else fraction = 0;
  }
  if (!learn_now) return;
  // The levels about the new size: those the move keeps are the old ones
  // shifted by the move.
  cv::Mat moved;
  if (p_.reuse_levels && fraction == 0) {
    moved.create(levels.rows, levels.cols, CV_32F);
    const int keep_from = std::max(0, -shift), keep_to = std::min(p_.scales, p_.scales - shift);
    levels.colRange(keep_from + shift, keep_to + shift).copyTo(moved.colRange(keep_from, keep_to));
    describe(sum, at, axis, size_, 0, keep_from, moved);
    describe(sum, at, axis, size_, keep_to, p_.scales, moved);
  } else {
    describe(sum, at, axis, size_, 0, p_.scales, moved);
  }
  learn(m, spectra(moved), false);
}

cv::Size2d ScaleFilter::track(const cv::Mat& frame, cv::Point2d centre, bool learn_now) {
  if (!initialised()) throw Error("scale filter: track() before init()");
  check_frame(frame);
  if (!std::isfinite(centre.x) || !std::isfinite(centre.y)) throw Error("scale filter: track() needs a finite centre");
  // Beyond the largest level's reach every patch is the nearest edge pixel:
  // a centre further out is moved in, which keeps the pixel arithmetic small.
  const double reach = std::max(size_.width, size_.height) * level_factors_.back() * level_factors_.back() + 8;
  centre.x = std::clamp(centre.x, -reach, frame.cols + reach);
  centre.y = std::clamp(centre.y, -reach, frame.rows + reach);
  cv::Point origin;
  const cv::Mat sum = integral_about(frame, centre, size_, origin);
  const cv::Point2d at = centre - cv::Point2d(origin);
  step(sum, at, kSize, learn_now);
  if (p_.aspect) step(sum, at, kAspect, learn_now);
  return size_;
}

}  // namespace ilnet::track
