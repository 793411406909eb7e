#pragma once
// MDNet's sample generators (py-MDNet's SampleGenerator), seeded: boxes drawn
// around a box and kept when their IoU with it lies in a range.
#include <functional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"
#include "ilnet/tracker_params.hpp"

namespace ilnet::track {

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
