#pragma once
// ILNET's first-frame feature maps (paper IV.B), from which every
// first-frame training sample is interpolated: the 139x139 maps at the
// init scales and the search-region map, forwarded once per alignment
// (IlnetParams::init_phases), once more per blurred copy
// (IlnetParams::init_blur_copies), per copy with other surroundings
// (IlnetParams::init_context_copies) and per turned or mirrored copy
// (init_rotation_copies, init_mirror_copies).
#include <vector>

#include <opencv2/core.hpp>

#include "feature_region.hpp"
#include "ilnet/backbone.hpp"
#include "ilnet/box.hpp"
#include "ilnet/tracker_params.hpp"

namespace ilnet::track {

// The same maps forwarded at other alignments or from other copies of the
// frame: training samples are spread over them.
using Phases = std::vector<const ScaleSpace*>;

struct FirstFrameMaps {
  std::vector<ScaleSpace> near;  // per copy: the 139x139 maps at every init scale
  std::vector<ScaleSpace> wide;  // per copy: the search-region map (scale 1)
  // Per copy: turned (init_rotation_copies), so that the box no longer fits
  // the target's extent; the box regressor learns from the others only.
  std::vector<bool> turned;
  Phases nears() const { return phases_of(near); }
  Phases wides() const { return phases_of(wide); }
  // `phases` (one per copy, as nears() gives them) without the turned copies.
  Phases unturned(const Phases& phases) const;
  // Each copy's maps as a later frame's space holds them: scale 1 from the
  // search-region map, the other scales from the 139 px maps
  // (IlnetParams::init_positives_like_search, regression_like_search).
  std::vector<ScaleSpace> like_search() const;
  static Phases phases_of(const std::vector<ScaleSpace>& spaces);
  // a[0], b[0], a[1], b[1], ...: samples spread over the result come from
  // both alternately. Requires a.size() == b.size().
  static Phases interleaved(const Phases& a, const Phases& b);
};

// Requires a target box inside `frame` (OnlineTracker::begin checks it).
// Guarantees near.size() == wide.size() == turned.size() >= 1, copy 0 the
// frame itself: copy k < init_phases (clamped
// to 1..8) is the frame at the k-th alignment, its crops shifted by
// (0, 0), (1/2, 1/2), (1/2, 0), (0, 1/2), (1/4, 1/4), (3/4, 3/4),
// (1/4, 3/4), (3/4, 1/4) of a scale-1 cell; then
// init_blur_copies (clamped to 0..4) copies of the frame blurred around the
// target by init_blur_sigma network pixels, at the first alignments again;
// then init_context_copies (clamped to 0..4) copies whose surroundings of
// the target are another part of the frame, copy k at alignment k modulo
// init_phases (continuing the blurred copies' turn); then
// init_rotation_copies (clamped to 0..4) copies turned about the target's
// centre by +d, -d, +2d, -2d degrees (d = init_rotation_degrees) and
// init_mirror_copies (clamped to 0..1) mirrored about it, at the alignments
// that follow.
// The frame of copy `copy` (0..3) with other surroundings: the frame moved
// by one search region (whole pixels) right, left, down or up, mirrored at
// its borders, blended with the frame itself, which is kept whole over
// `target` and gives way to the moved one over the next two
// init_context_margin of the target's size (half and half at one; no sharp
// seam outlines the target). A target near a border may see its own mirror
// image in the moved part. Requires a non-empty 8-bit frame; the result has
// its size and type.
cv::Mat context_swapped_frame(const cv::Mat& frame, const Box& target, int copy, const IlnetParams& p);

// The frame turned by `degrees` (counter-clockwise, as the image shows it)
// about the target's centre, then, if `mirrored`, mirrored left to right
// about that centre; what comes from beyond the frame is its mirror image
// (BORDER_REFLECT_101). The target box stays where it was: the turned
// target's corners leave it as a rotated object's do. Requires a non-empty
// frame; the result has its size and type.
cv::Mat turned_frame(const cv::Mat& frame, const Box& target, double degrees, bool mirrored);

FirstFrameMaps forward_first_frame_maps(Backbone& net, const cv::Mat& frame, const Box& target,
                                        const IlnetParams& p);

}  // namespace ilnet::track
