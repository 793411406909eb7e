#pragma once
// Feature maps of frame regions and patch features read from them by
// interpolation (paper III.A-C).
//
// A Region is a crop of the frame resampled so that a box of `scale` times
// the base size (w, h) spans kTargetPixels (75) network pixels, then forwarded
// once. The feature of a patch is the 3x3 grid of cells around the patch
// centre, cells 16 network pixels = (16/75) * patch size apart: for VGG-M at
// the patch's own scale this is exactly the conv3 output of the patch cropped
// to 107x107. Any position comes from bilinear interpolation of the map (at
// the map's own aspect all nine cells share one set of weights; another
// aspect spaces the cells ax and ay apart), any scale between two regions'
// scales from linear interpolation in log-scale between them.
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/backbone.hpp"
#include "ilnet/box.hpp"

namespace ilnet::track {

constexpr double kTargetPixels = 75.0;  // network pixels a target spans (MDNet: 107 * 75/107)
constexpr int kPatchInput = 107;        // MDNet's patch size

struct Region {
  FeatureMap map;
  cv::Point2d center;      // image point at the network input's centre
  double sx = 1, sy = 1;   // network pixels per image pixel
  double scale = 1;        // patch scale this region represents (relative to the base size)
  cv::Size input;          // network input size
  cv::Point2d first;       // network-pixel centre of cell (0, 0)
  double jump = 16;        // network pixels between cells

  // Fractional cell coordinate (col, row) of an image point.
  cv::Point2d cell_of(double x, double y) const;
  // Image point of a fractional cell coordinate.
  cv::Point2d image_of(double col, double row) const;
  // True when the 3x3 grid of a patch centred at (x, y) lies inside the map.
  // ax, ay: the grid's spacing in cells across and down (1: the region's own
  // aspect; a patch ax times wider and ay times taller than that aspect).
  bool covers(double x, double y, double ax = 1, double ay = 1) const;
  // The 3x3xC feature (9C floats, cell-major) of a patch centred at (x, y),
  // by bilinear interpolation, its cells ax and ay cells apart. Requires
  // covers(x, y, ax, ay).
  void patch_feature(double x, double y, float* out, double ax = 1, double ay = 1) const;
};

// Warps a region of `frame` into a network input of `input` pixels: image
// point `center` to the input's centre, `sx`, `sy` network pixels per image
// pixel; outside the frame mid-grey (128), as py-MDNet pads its crops (a
// replicated border made patches at the image edge look like the target).
cv::Mat crop(const cv::Mat& frame, cv::Point2d center, double sx, double sy, cv::Size input);

// Forwards regions centred at `center`, each of `input` pixels, one per scale
// in `scales`, for base size (w, h). One batch.
std::vector<Region> forward_regions(Backbone& net, const cv::Mat& frame, cv::Point2d center, double base_w,
                                    double base_h, const std::vector<double>& scales, cv::Size input);

// A set of regions at several scales around one place: patch features at any
// scale between the smallest and largest by interpolating the two bracketing
// regions (a region of exactly the patch's scale is used alone).
class ScaleSpace {
 public:
  // base_w / base_h: the size that scale 1 means.
  ScaleSpace(double base_w, double base_h) : base_w_(base_w), base_h_(base_h) {}
  void add(Region r);
  const std::vector<Region>& regions() const { return regions_; }

  // Scale of a box relative to the base size (geometric mean of w and h ratios).
  double scale_of(const Box& b) const;
  // How much wider (ax) and taller (ay) than the base aspect a box is at its
  // scale (ax * ay = 1; both exactly 1 within 1e-6): its cells are read ax
  // and ay cells apart, as a forwarded patch warped to 75x75 would see them.
  std::pair<double, double> aspect_of(const Box& b) const;
  // True when the box's feature can be interpolated.
  bool covers(const Box& b) const;
  // 9C floats. Requires covers(b).
  void feature(const Box& b, float* out) const;
  int feature_size() const { return regions_.empty() ? 0 : 9 * regions_[0].map.channels; }

 private:
  // The two regions bracketing scale s and the weight of the second.
  bool bracket(double s, int& lo, int& hi, double& t) const;
  double base_w_, base_h_;
  std::vector<Region> regions_;  // sorted by scale
};

}  // namespace ilnet::track
