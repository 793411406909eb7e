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

}  // namespace

FirstFrameMaps forward_first_frame_maps(Backbone& net, const cv::Mat& frame, const Box& target,
                                        const IlnetParams& p) {
  // Half-cell shifts first, then the quarter-cell diagonals.
  static constexpr double kPhaseShifts[8][2] = {{0, 0},       {0.5, 0.5},   {0.5, 0},     {0, 0.5},
                                                {0.25, 0.25}, {0.75, 0.75}, {0.25, 0.75}, {0.75, 0.25}};
  const int phases = std::clamp(p.init_phases, 1, 8);
  const int copies = phases + std::clamp(p.init_blur_copies, 0, 4);
  FirstFrameMaps maps;
  cv::Mat blurred;
  double jump = 16;  // network pixels between cells, known after the first forward
  for (int k = 0; k < copies; ++k) {
    if (k == phases) blurred = blurred_around_target(frame, target, p);
    const cv::Mat& source = k < phases ? frame : blurred;
    const double dx = kPhaseShifts[k % phases][0] * jump * target.w / kTargetPixels;
    const double dy = kPhaseShifts[k % phases][1] * jump * target.h / kTargetPixels;
    const cv::Point2d c(target.center_x() + dx, target.center_y() + dy);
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
