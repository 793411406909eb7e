#include "box_ops.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "feature_region.hpp"

namespace ilnet::track {

Box clamp_box(Box b, cv::Size image) {
  b.w = std::clamp(b.w, 10.0, double(image.width));
  b.h = std::clamp(b.h, 10.0, double(image.height));
  const double cx = std::clamp(b.center_x(), 0.0, image.width - 1.0);
  const double cy = std::clamp(b.center_y(), 0.0, image.height - 1.0);
  return box_at_centre(cx, cy, b.w, b.h);
}

bool inside_image(const Box& b, cv::Size image) {
  const double sx = 0.1 * b.w + 1e-6, sy = 0.1 * b.h + 1e-6;
  return b.x >= -sx && b.y >= -sy && b.x + b.w <= image.width + sx && b.y + b.h <= image.height + sy;
}

double jump_in_sizes(const Box& from, const Box& to) {
  return std::max(std::abs(to.center_x() - from.center_x()) / from.w,
                  std::abs(to.center_y() - from.center_y()) / from.h);
}

Box keep_inside(Box b, cv::Size image) {
  b = clamp_box(b, image);
  const double cx = std::clamp(b.center_x(), b.w / 2, image.width - b.w / 2);
  const double cy = std::clamp(b.center_y(), b.h / 2, image.height - b.h / 2);
  return box_at_centre(cx, cy, b.w, b.h);
}

double probability_of(double margin) { return 1.0 / (1.0 + std::exp(-margin)); }

std::pair<Box, double> mean_of_best(const std::vector<Box>& boxes, const std::vector<float>& margin, std::size_t k) {
  std::vector<std::size_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  k = std::min(k, order.size());
  std::partial_sort(order.begin(), order.begin() + k, order.end(),
                    [&](std::size_t a, std::size_t b) { return margin[a] > margin[b]; });
  Box m{0, 0, 0, 0};
  double score = 0;  // the mean margin
  for (std::size_t i = 0; i < k; ++i) {
    const Box& b = boxes[order[i]];
    m.x += b.x / k, m.y += b.y / k, m.w += b.w / k, m.h += b.h / k;
    score += margin[order[i]] / double(k);
  }
  return {m, score};
}

}  // namespace ilnet::track
