#include "samples.hpp"

#include <algorithm>
#include <cmath>

namespace ilnet::track {

std::vector<Box> draw_samples(const Box& c, std::size_t n, const SamplerParams& p, cv::Size image, double iou_min,
                              double iou_max, std::mt19937_64& rng, const std::function<bool(const Box&)>& accept) {
  std::normal_distribution<double> normal(0.0, 0.5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0), unit(0.0, 1.0);
  auto clipped = [&] { return std::clamp(normal(rng), -1.0, 1.0); };
  const double mean_size = (c.w + c.h) / 2;
  std::vector<Box> out;
  for (std::size_t tries = 0; out.size() < n && tries < 100 * n; ++tries) {
    double cx = c.center_x(), cy = c.center_y(), s;
    switch (p.kind) {
      case SampleKind::kGaussian:
        cx += p.trans * mean_size * clipped();
        cy += p.trans * mean_size * clipped();
        s = std::pow(1.05, p.scale * clipped());
        break;
      case SampleKind::kUniform:
        cx += p.trans * mean_size * uniform(rng);
        cy += p.trans * mean_size * uniform(rng);
        s = std::pow(1.05, p.scale * uniform(rng));
        break;
      case SampleKind::kWhole:
      default:
        cx = unit(rng) * image.width;
        cy = unit(rng) * image.height;
        s = std::pow(1.05, p.scale * uniform(rng));
        break;
    }
    double w = c.w * s, h = c.h * s;
    if (p.aspect > 1) w *= std::pow(p.aspect, uniform(rng)), h *= std::pow(p.aspect, uniform(rng));
    const Box b = box_at_centre(cx, cy, w, h);
    if (cx < 0 || cy < 0 || cx >= image.width || cy >= image.height || b.w < 10 || b.h < 10) continue;
    const double o = iou(b, c);
    if (o < iou_min || o > iou_max) continue;
    if (accept && !accept(b)) continue;
    out.push_back(b);
  }
  return out;
}

}  // namespace ilnet::track
