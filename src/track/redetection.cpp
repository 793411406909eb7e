#include "redetection.hpp"

#include <algorithm>
#include <cmath>

#include "box_ops.hpp"

namespace ilnet::track {

void Redetection::reset() {
  lost_frames_ = 0;
  pending_.reset();
  confirmed_ = 0;
  misses_since_pending_ = 0;
}

void Redetection::miss() {
  ++lost_frames_;
  if (pending_ && misses_since_pending_ < p_.confirm_gap) {
    ++misses_since_pending_;
    return;
  }
  pending_.reset();
  confirmed_ = 0;
  misses_since_pending_ = 0;
}

namespace {
// Whether the centres of a and b lie within `sizes` mean sizes of a.
bool near(const Box& a, const Box& b, double sizes) {
  return std::hypot(a.center_x() - b.center_x(), a.center_y() - b.center_y()) <= sizes * (a.w + a.h) / 2;
}
}  // namespace

Redetection::Detection Redetection::detect(const Box& b, const Box& last) {
  if (p_.accept_near > 0 && jump_in_sizes(last, b) <= p_.accept_near) {
    reset();
    return Detection::kNearLast;
  }
  const bool agrees = pending_ && near(b, *pending_, p_.confirm_distance);
  confirmed_ = agrees ? confirmed_ + 1 : 1;
  pending_ = b;
  misses_since_pending_ = 0;
  if (confirmed_ < p_.confirm_frames) {
    ++lost_frames_;
    return Detection::kPending;
  }
  reset();
  return Detection::kConfirmed;
}

std::size_t Redetection::frames_to_max() const {
  if (p_.widen_step <= 0 || p_.max_search_input <= p_.search_input) return 1;
  return std::size_t((p_.max_search_input - p_.search_input + p_.widen_step - 1) / p_.widen_step);
}

std::vector<cv::Point2d> Redetection::scan_tiles(cv::Size image, cv::Point2d half) {
  auto centres = [](int length, double half_extent) {
    const double span = std::max(2 * half_extent, 1.0);
    const int n = std::max(1, int(std::ceil(length / span)));
    std::vector<double> at;
    for (int i = 0; i < n; ++i) at.push_back((i + 0.5) * length / n);
    return at;
  };
  std::vector<cv::Point2d> tiles;
  for (double y : centres(image.height, half.y))
    for (double x : centres(image.width, half.x)) tiles.emplace_back(x, y);
  return tiles;
}

}  // namespace ilnet::track
