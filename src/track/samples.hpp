#pragma once
// MDNet's sample generators (py-MDNet's SampleGenerator), seeded: boxes drawn
// around a box and kept when their IoU with it lies in a range.
#include <functional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"

namespace ilnet::track {

enum class SampleKind {
  kGaussian,  // centre + trans * mean(w, h) * clip(N(0, .5), -1, 1); size * 1.05^(scale * clip(N(0, .5), -1, 1))
  kUniform,   // centre + trans * mean(w, h) * U(-1, 1); size * 1.05^(scale * U(-1, 1))
  kWhole,     // anywhere in the image; size * 1.05^(scale * U(-1, 1))
};

struct SamplerParams {
  SampleKind kind = SampleKind::kGaussian;
  double trans = 0.1;
  double scale = 1.3;
  double aspect = 1.0;  // > 1: width and height each also times aspect^U(-1, 1) (py-MDNet's aspect)
};

// A sampler and the IoU range with the box it samples around that a sample
// must fall in.
struct SampleRule {
  SamplerParams sampler;
  double iou_min = 0.0, iou_max = 1.0;
};

// Up to n boxes with iou_min <= IoU(box, center) <= iou_max, inside the image
// (centre inside, size at least 10 px) and accepted by `accept` (e.g. within
// an interpolation range). Gives up after 100 * n draws and returns what it
// has: the caller decides whether that is enough.
std::vector<Box> draw_samples(const Box& center, std::size_t n, const SamplerParams& params, cv::Size image,
                              double iou_min, double iou_max, std::mt19937_64& rng,
                              const std::function<bool(const Box&)>& accept = {});
inline std::vector<Box> draw_samples(const Box& center, std::size_t n, const SampleRule& rule, cv::Size image,
                                     std::mt19937_64& rng, const std::function<bool(const Box&)>& accept = {}) {
  return draw_samples(center, n, rule.sampler, image, rule.iou_min, rule.iou_max, rng, accept);
}

}  // namespace ilnet::track
