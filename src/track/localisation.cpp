#include "localisation.hpp"

#include <algorithm>
#include <string>

#include "ilnet/error.hpp"
#include "samples.hpp"

namespace ilnet::track {

Box move_by_class(const Box& b, int cls, double shift) {
  const double dx = shift * b.w, dy = shift * b.h;
  switch (cls) {
    case kUp:  // the target is in the upper part: move the patch up
      return {b.x, b.y - dy, b.w, b.h};
    case kDown:
      return {b.x, b.y + dy, b.w, b.h};
    case kLeft:
      return {b.x - dx, b.y, b.w, b.h};
    case kRight:
      return {b.x + dx, b.y, b.w, b.h};
    case kMiddle:
      return b;
    default:
      throw Error("move_by_class: no localisation class " + std::to_string(cls));
  }
}

std::vector<Box> localisation_patches(const Box& target, int cls, int n, double shift, double sigma, cv::Size image,
                                      std::mt19937_64& rng, const std::function<bool(const Box&)>& accept) {
  static constexpr int kOpposite[kLocalisationClasses] = {kDown, kUp, kRight, kLeft, kMiddle};
  if (cls < 0 || cls >= kLocalisationClasses)
    throw Error("localisation_patches: no localisation class " + std::to_string(cls));
  const Box centre = move_by_class(target, kOpposite[cls], shift);
  return draw_samples(centre, std::size_t(std::max(0, n)), {SampleKind::kGaussian, 2 * sigma, 0.5}, image, 0.0, 1.0,
                      rng, [&](const Box& b) { return iou(b, target) >= 0.7 && (!accept || accept(b)); });
}

}  // namespace ilnet::track
