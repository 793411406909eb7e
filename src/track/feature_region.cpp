#include "feature_region.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "ilnet/error.hpp"

namespace ilnet::track {

cv::Point2d Region::cell_of(double x, double y) const {
  const double u = (x - center.x) * sx + (input.width - 1) / 2.0;
  const double v = (y - center.y) * sy + (input.height - 1) / 2.0;
  return {(u - first.x) / jump, (v - first.y) / jump};
}

cv::Point2d Region::image_of(double col, double row) const {
  const double u = first.x + col * jump, v = first.y + row * jump;
  return {center.x + (u - (input.width - 1) / 2.0) / sx, center.y + (v - (input.height - 1) / 2.0) / sy};
}

bool Region::covers(double x, double y, double ax, double ay) const {
  const cv::Point2d c = cell_of(x, y);
  const double eps = 1e-9;
  return c.x >= ax - eps && c.y >= ay - eps && c.x <= map.width - 1 - ax + eps && c.y <= map.height - 1 - ay + eps;
}

namespace {

// Bilinear blend of the four cells right and below of (r, col), weights tx
// across and ty down, into out (C floats); the last row / column repeats.
void blend_cells(const FeatureMap& map, int r, int col, float tx, float ty, float* out) {
  const float w00 = (1 - tx) * (1 - ty), w01 = tx * (1 - ty), w10 = (1 - tx) * ty, w11 = tx * ty;
  const int r1 = std::min(r + 1, map.height - 1), col1 = std::min(col + 1, map.width - 1);
  const float *a = map.cell(r, col), *b = map.cell(r, col1), *d = map.cell(r1, col), *e = map.cell(r1, col1);
  for (int k = 0; k < map.channels; ++k) out[k] = w00 * a[k] + w01 * b[k] + w10 * d[k] + w11 * e[k];
}

}  // namespace

void Region::patch_feature(double x, double y, float* out, double ax, double ay) const {
  const cv::Point2d c = cell_of(x, y);
  const int C = map.channels;
  if (ax != 1 || ay != 1) {  // each cell on its own bilinear weights
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j, out += C) {
        const double px = std::clamp(c.x + j * ax, 0.0, map.width - 1.0), py = std::clamp(c.y + i * ay, 0.0, map.height - 1.0);
        const int col = std::min(int(std::floor(px)), std::max(map.width - 2, 0));
        const int r = std::min(int(std::floor(py)), std::max(map.height - 2, 0));
        blend_cells(map, r, col, float(std::clamp(px - col, 0.0, 1.0)), float(std::clamp(py - r, 0.0, 1.0)), out);
      }
    return;
  }
  // The patch's own aspect: all nine cells share one set of weights.
  const int c0 = std::clamp(int(std::floor(c.x + 1e-9)), 1, map.width - 2);
  const int r0 = std::clamp(int(std::floor(c.y + 1e-9)), 1, map.height - 2);
  const float tx = float(std::clamp(c.x - c0, 0.0, 1.0)), ty = float(std::clamp(c.y - r0, 0.0, 1.0));
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j, out += C) blend_cells(map, r0 + i, c0 + j, tx, ty, out);
}

cv::Mat crop(const cv::Mat& frame, cv::Point2d center, double sx, double sy, cv::Size input) {
  const cv::Matx23d m(sx, 0, (input.width - 1) / 2.0 - sx * center.x, 0, sy, (input.height - 1) / 2.0 - sy * center.y);
  cv::Mat out;
  cv::warpAffine(frame, out, m, input, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(128));
  return out;
}

std::vector<Region> forward_regions(Backbone& net, const cv::Mat& frame, cv::Point2d center, double base_w,
                                    double base_h, const std::vector<double>& scales, cv::Size input) {
  std::vector<cv::Mat> crops;
  std::vector<Region> regions(scales.size());
  const cv::Point2d first = net.cell_center(0, 0, input);
  const double jump = net.cell_center(0, 1, input).x - first.x;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    Region& r = regions[i];
    r.center = center;
    r.scale = scales[i];
    r.sx = kTargetPixels / (scales[i] * base_w);
    r.sy = kTargetPixels / (scales[i] * base_h);
    r.input = input;
    r.first = first;
    r.jump = jump;
    crops.push_back(crop(frame, center, r.sx, r.sy, input));
  }
  auto maps = net.forward(crops);
  for (std::size_t i = 0; i < scales.size(); ++i) regions[i].map = std::move(maps[i]);
  return regions;
}

void ScaleSpace::add(Region r) {
  regions_.push_back(std::move(r));
  std::sort(regions_.begin(), regions_.end(), [](const Region& a, const Region& b) { return a.scale < b.scale; });
}

double ScaleSpace::scale_of(const Box& b) const { return std::sqrt((b.w / base_w_) * (b.h / base_h_)); }

std::pair<double, double> ScaleSpace::aspect_of(const Box& b) const {
  const double s = scale_of(b), ax = b.w / base_w_ / s, ay = b.h / base_h_ / s;
  if (std::abs(ax - 1) < 1e-6 && std::abs(ay - 1) < 1e-6) return {1.0, 1.0};
  return {ax, ay};
}

bool ScaleSpace::bracket(double s, int& lo, int& hi, double& t) const {
  const double eps = 1e-6;
  if (regions_.empty() || s < regions_.front().scale * (1 - eps) || s > regions_.back().scale * (1 + eps)) return false;
  for (std::size_t i = 0; i < regions_.size(); ++i)
    if (std::abs(std::log(s / regions_[i].scale)) < eps) {
      lo = hi = int(i), t = 0;
      return true;
    }
  for (std::size_t i = 0; i + 1 < regions_.size(); ++i)
    if (regions_[i].scale <= s && s <= regions_[i + 1].scale) {
      lo = int(i), hi = int(i + 1);
      t = std::log(s / regions_[i].scale) / std::log(regions_[i + 1].scale / regions_[i].scale);
      return true;
    }
  return false;
}

bool ScaleSpace::covers(const Box& b) const {
  int lo, hi;
  double t;
  if (!bracket(scale_of(b), lo, hi, t)) return false;
  const auto [ax, ay] = aspect_of(b);
  return regions_[lo].covers(b.center_x(), b.center_y(), ax, ay) && regions_[hi].covers(b.center_x(), b.center_y(), ax, ay);
}

void ScaleSpace::feature(const Box& b, float* out) const {
  int lo, hi;
  double t;
  if (!bracket(scale_of(b), lo, hi, t)) throw Error("ScaleSpace::feature: scale outside the interpolation range");
  const auto [ax, ay] = aspect_of(b);
  regions_[lo].patch_feature(b.center_x(), b.center_y(), out, ax, ay);
  if (lo == hi) return;
  std::vector<float> other(feature_size());
  regions_[hi].patch_feature(b.center_x(), b.center_y(), other.data(), ax, ay);
  const float w = float(t);
  for (int k = 0; k < feature_size(); ++k) out[k] = (1 - w) * out[k] + w * other[k];
}

}  // namespace ilnet::track
