#include "first_frame_maps.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace ilnet::track {

namespace {

// The frame with the search region around the target blurred by
// init_blur_sigma network pixels (image pixels: sigma * w / 75 across,
// sigma * h / 75 down, as the crops warp the target to 75 x 75).
cv::Mat blurred_around_target(const cv::Mat& frame, const Box& target, const IlnetParams& p) {
  const double sx = p.init_blur_sigma * target.w / kTargetPixels, sy = p.init_blur_sigma * target.h / kTargetPixels;
  const double half_w = 0.5 * p.search_input / kTargetPixels * target.w + 3 * sx;
  const double half_h = 0.5 * p.search_input / kTargetPixels * target.h + 3 * sy;
  const cv::Point top_left(int(std::floor(target.center_x() - half_w)), int(std::floor(target.center_y() - half_h)));
  const cv::Point bottom_right(int(std::ceil(target.center_x() + half_w)),
                               int(std::ceil(target.center_y() + half_h)));
  const cv::Rect area = cv::Rect(top_left, bottom_right) & cv::Rect(0, 0, frame.cols, frame.rows);
  cv::Mat out = frame.clone();
  if (!area.empty()) cv::GaussianBlur(frame(area), out(area), cv::Size(0, 0), sx, sy, cv::BORDER_REFLECT);
  return out;
}

// Rotation copy `copy`: +d, -d, +2d, -2d degrees (d = init_rotation_degrees).
double rotation_of(int copy, const IlnetParams& p) {
  return (copy % 2 == 0 ? 1 : -1) * (copy / 2 + 1) * p.init_rotation_degrees;
}

}  // namespace

cv::Mat context_swapped_frame(const cv::Mat& frame, const Box& target, int copy, const IlnetParams& p) {
  static constexpr int kDirections[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  // Whole pixels, so that the moved part stays as sharp as the frame.
  const double span_x = std::round(p.search_input / kTargetPixels * target.w);
  const double span_y = std::round(p.search_input / kTargetPixels * target.h);
  const cv::Matx23d move(1, 0, kDirections[copy % 4][0] * span_x, 0, 1, kDirections[copy % 4][1] * span_y);
  cv::Mat other;
  cv::warpAffine(frame, other, move, frame.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  const double mx = p.init_context_margin * target.w, my = p.init_context_margin * target.h;
  cv::Mat keep(frame.size(), CV_32F, cv::Scalar(0));
  const cv::Rect inner = cv::Rect(cv::Point(int(std::floor(target.x - mx)), int(std::floor(target.y - my))),
                                  cv::Point(int(std::ceil(target.x + target.w + mx)),
                                            int(std::ceil(target.y + target.h + my)))) &
                         cv::Rect(0, 0, frame.cols, frame.rows);
  keep(inner).setTo(1.0);
  // The edge spreads +-3 sigma = one margin around `inner`: the box kept
  // whole, half and half one margin beyond it, the frame moved from two
  // margins beyond it. Replicated at the image's borders, so that a box
  // touching one is kept whole too.
  cv::GaussianBlur(keep, keep, cv::Size(0, 0), std::max(mx, 0.5) / 3, std::max(my, 0.5) / 3, cv::BORDER_REPLICATE);
  cv::Mat a, b, out;
  frame.convertTo(a, CV_32F);
  other.convertTo(b, CV_32F);
  cv::Mat keep3;
  cv::merge(std::vector<cv::Mat>(std::size_t(frame.channels()), keep), keep3);
  out = a.mul(keep3) + b.mul(cv::Scalar::all(1.0) - keep3);
  out.convertTo(out, frame.type());
  return out;
}

cv::Mat turned_frame(const cv::Mat& frame, const Box& target, double degrees, bool mirrored) {
  // The box's centre in OpenCV's pixel coordinates (pixel i's centre at i):
  // the box covers columns x .. x + w - 1, so the mirror keeps it in place.
  const cv::Point2f centre(float(target.center_x() - 0.5), float(target.center_y() - 0.5));
  cv::Matx23d move = cv::getRotationMatrix2D(centre, degrees, 1.0);
  if (mirrored) {  // then x -> 2 cx - x: the turned frame mirrored about the target's centre
    for (int j = 0; j < 3; ++j) move(0, j) = -move(0, j);
    move(0, 2) += 2 * double(centre.x);
  }
  cv::Mat out;
  cv::warpAffine(frame, out, move, frame.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return out;
}

FirstFrameMaps forward_first_frame_maps(Backbone& net, const cv::Mat& frame, const Box& target,
                                        const IlnetParams& p) {
  // Half-cell shifts first, then the quarter-cell diagonals.
  static constexpr double kPhaseShifts[8][2] = {{0, 0},       {0.5, 0.5},   {0.5, 0},     {0, 0.5},
                                                {0.25, 0.25}, {0.75, 0.75}, {0.25, 0.75}, {0.75, 0.25}};
  const int phases = std::clamp(p.init_phases, 1, 8);
  const int blurs = phases + std::clamp(p.init_blur_copies, 0, 4);
  const int contexts = blurs + std::clamp(p.init_context_copies, 0, 4);
  const int rotations = contexts + std::clamp(p.init_rotation_copies, 0, 4);
  const int copies = rotations + std::clamp(p.init_mirror_copies, 0, 1);
  FirstFrameMaps maps;
  cv::Mat blurred, other;
  double jump = 16;  // network pixels between cells, known after the first forward
  for (int k = 0; k < copies; ++k) {
    if (k == phases && k < blurs) blurred = blurred_around_target(frame, target, p);
    const bool turned = k >= contexts && k < rotations;
    if (k >= blurs && k < contexts) other = context_swapped_frame(frame, target, k - blurs, p);
    if (turned) other = turned_frame(frame, target, rotation_of(k - contexts, p), false);
    if (k >= rotations) other = turned_frame(frame, target, 0.0, true);
    const cv::Mat& source = k < phases ? frame : k < blurs ? blurred : other;
    const double dx = kPhaseShifts[k % phases][0] * jump * target.w / kTargetPixels;
    const double dy = kPhaseShifts[k % phases][1] * jump * target.h / kTargetPixels;
    const cv::Point2d c(target.center_x() + dx, target.center_y() + dy);
    maps.turned.push_back(turned);
    maps.near.emplace_back(target.w, target.h);
    for (auto& r : forward_regions(net, source, c, target.w, target.h, p.init_scales, {p.map_input, p.map_input}))
      jump = r.jump, maps.near.back().add(std::move(r));
    maps.wide.emplace_back(target.w, target.h);
    maps.wide.back().add(
        forward_regions(net, source, c, target.w, target.h, {1.0}, {p.search_input, p.search_input})[0]);
  }
  return maps;
}

std::vector<ScaleSpace> FirstFrameMaps::like_search() const {
  std::vector<ScaleSpace> out;
  for (std::size_t k = 0; k < near.size(); ++k) {
    out.push_back(wide[k]);
    for (const Region& r : near[k].regions())
      if (r.scale != 1.0) out.back().add(r);
  }
  return out;
}

Phases FirstFrameMaps::unturned(const Phases& phases) const {
  Phases out;
  for (std::size_t k = 0; k < phases.size(); ++k)
    if (!turned.at(k)) out.push_back(phases[k]);
  return out;
}

Phases FirstFrameMaps::phases_of(const std::vector<ScaleSpace>& spaces) {
  Phases out;
  for (const auto& s : spaces) out.push_back(&s);
  return out;
}

Phases FirstFrameMaps::interleaved(const Phases& a, const Phases& b) {
  Phases out;
  for (std::size_t k = 0; k < a.size(); ++k) out.push_back(a[k]), out.push_back(b.at(k));
  return out;
}

}  // namespace ilnet::track
