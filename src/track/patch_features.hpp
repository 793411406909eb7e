#pragma once
// Patch features of the CNN trackers (paper III): forwarded as 107x107 crops
// (MDNet's way) or interpolated from feature maps of larger regions
// (ILNET's), both as the 3x3 grid of cells at the patch centre, 9C floats.
#include <vector>

#include <opencv2/core.hpp>

#include "feature_region.hpp"
#include "ilnet/backbone.hpp"
#include "sample_store.hpp"

namespace ilnet::track {

class PatchFeatures {
 public:
  // Requires: net outlives this object.
  explicit PatchFeatures(Backbone& net) : net_(net), dim_(9 * net.info().channels) {}
  int dim() const { return dim_; }

  // Forgets the feature scale: the next features set it anew (a new target).
  void reset() { feature_scale_ = 0; }

  // Appends to `s` the features of patches forwarded as 107x107 crops,
  // `batch` crops a forward pass.
  void forward(const cv::Mat& frame, const std::vector<Box>& boxes, int batch, Samples& s);

  // Appends to `s` the features of `boxes` interpolated from `space`.
  // Requires: space.covers(b) for every box.
  void interpolate(const ScaleSpace& space, const std::vector<Box>& boxes, Samples& s);
  // Appends to `s` the feature of each boxes[i] interpolated from *spaces[i].
  // Requires: spaces.size() == boxes.size() and spaces[i]->covers(boxes[i]).
  void interpolate(const std::vector<const ScaleSpace*>& spaces, const std::vector<Box>& boxes, Samples& s);

 private:
  // Features are divided by the RMS of the first features after reset(), so
  // one set of learning rates serves backbones of very different activation
  // ranges.
  void scale(Samples& s, std::size_t first_row);
  // Both interpolate()s: box i from space_of(i), without a per-call list on
  // the per-frame path.
  template <class SpaceOf>
  void interpolate_each(const std::vector<Box>& boxes, Samples& s, SpaceOf space_of);

  Backbone& net_;
  int dim_;
  double feature_scale_ = 0;
};

}  // namespace ilnet::track
