#include "patch_features.hpp"

#include <cmath>

namespace ilnet::track {

void PatchFeatures::forward(const cv::Mat& frame, const std::vector<Box>& boxes, int batch, Samples& s) {
  const std::size_t first_row = s.count();
  float* out = s.grow(boxes.size());
  const cv::Size input(kPatchInput, kPatchInput);
  const cv::Point2d first = net_.cell_center(0, 0, input);
  const double jump = net_.cell_center(0, 1, input).x - first.x;
  for (std::size_t start = 0; start < boxes.size(); start += batch) {
    const std::size_t end = std::min(boxes.size(), start + batch);
    std::vector<cv::Mat> crops;
    std::vector<Region> regions(end - start);
    for (std::size_t i = start; i < end; ++i) {
      Region& r = regions[i - start];
      r.center = {boxes[i].center_x(), boxes[i].center_y()};
      r.sx = kTargetPixels / boxes[i].w, r.sy = kTargetPixels / boxes[i].h;
      r.input = input, r.first = first, r.jump = jump;
      crops.push_back(crop(frame, r.center, r.sx, r.sy, input));
    }
    auto maps = net_.forward(crops);
    for (std::size_t i = start; i < end; ++i) {
      Region& r = regions[i - start];
      r.map = std::move(maps[i - start]);
      r.patch_feature(r.center.x, r.center.y, out + i * s.dim);
    }
  }
  scale(s, first_row);
}

void PatchFeatures::interpolate(const ScaleSpace& space, const std::vector<Box>& boxes, Samples& s) {
  interpolate_each(boxes, s, [&](std::size_t) -> const ScaleSpace& { return space; });
}

void PatchFeatures::interpolate(const std::vector<const ScaleSpace*>& spaces, const std::vector<Box>& boxes,
                                Samples& s) {
  interpolate_each(boxes, s, [&](std::size_t i) -> const ScaleSpace& { return *spaces[i]; });
}

template <class SpaceOf>
void PatchFeatures::interpolate_each(const std::vector<Box>& boxes, Samples& s, SpaceOf space_of) {
  const std::size_t first_row = s.count();
  float* out = s.grow(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) space_of(i).feature(boxes[i], out + i * s.dim);
  scale(s, first_row);
}

void PatchFeatures::scale(Samples& s, std::size_t first_row) {
  float* begin = s.rows.data() + first_row * s.dim;
  const std::size_t n = s.rows.size() - first_row * s.dim;
  if (feature_scale_ <= 0) {
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += double(begin[i]) * begin[i];
    feature_scale_ = n == 0 ? 1.0 : 1.0 / std::sqrt(sum / n + 1e-12);
  }
  const float factor = float(feature_scale_);
  for (std::size_t i = 0; i < n; ++i) begin[i] *= factor;
}

}  // namespace ilnet::track
