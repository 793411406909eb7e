#pragma once
// Where ILNET searches while it has lost the target, and when it trusts a
// detection again (issue #9; MDNet widens its sampling range on failure).
//
// Lost, the search region grows by widen_step input pixels a frame around
// the last position up to max_search_input; from there on, every other frame
// searches one tile of a scan over the whole frame, the others the last
// position again (a target that was hidden mostly comes back where it left).
// A confident detection is only believed when confirm_frames of them in a
// row agree (each centre within confirm_distance mean sizes of the last;
// with confirm_gap, up to that many frames without one may come between
// them); the search stays on the pending detection meanwhile. With
// accept_near, one near the last box before the loss is believed at once.
#include <cstddef>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"

namespace ilnet::track {

struct RedetectionParams {
  int search_input = 299;       // the search input while tracking
  int widen_step = 64;          // input pixels added a lost frame
  int max_search_input = 491;   // the largest search input
  int confirm_frames = 2;       // confident detections in a row that end the loss (1: the first)
  double confirm_distance = 1.0;  // between successive detections' centres, in mean sizes (w + h) / 2
  // Frames without a confident detection that a pending detection outlives
  // (0: the detections that confirm come in a row).
  int confirm_gap = 0;
  bool scan = true;             // widened to the most, scan the whole frame (else stay at the last position)
  // A confident detection whose centre lies within this many widths across
  // and heights down of the last box before the loss ends it at once (0:
  // every detection waits for confirm_frames).
  double accept_near = 0.0;
};

class Redetection {
 public:
  explicit Redetection(const RedetectionParams& p) : p_(p) {}

  struct Search {
    cv::Point2d centre;
    int input = 299;
  };

  // Back to tracking (a new target, or the target found again).
  void reset();
  bool lost() const { return lost_frames_ > 0; }
  std::size_t lost_frames() const { return lost_frames_; }

  // Where to search this frame for a target of the box's size last seen at
  // `last`. half_cover(input): the half-width and half-height in image pixels
  // of the area whose candidates a search of that input size scores.
  template <class HalfCover>
  Search next(const Box& last, cv::Size image, HalfCover half_cover) const {
    const cv::Point2d at(last.center_x(), last.center_y());
    if (!lost()) return {at, p_.search_input};
    if (pending_) return {{pending_->center_x(), pending_->center_y()}, p_.search_input};
    const int widened = int(std::min<std::size_t>(std::size_t(p_.max_search_input),
                                                  std::size_t(p_.search_input) + lost_frames_ * p_.widen_step));
    if (widened < p_.max_search_input || !p_.scan) return {at, widened};
    const std::size_t since_max = lost_frames_ - frames_to_max();
    if (since_max % 2 == 0) return {at, widened};
    const cv::Point2d half = half_cover(widened);
    const auto tiles = scan_tiles(image, half);
    return {tiles[(since_max / 2) % tiles.size()], widened};
  }

  // This frame brought no confident detection: (still) lost, and a pending
  // detection is dropped once confirm_gap such frames have followed it.
  void miss();

  // What a confident detection while lost did: it awaits confirmation, or
  // it ended the loss (then the state is back to tracking), confirmed or as
  // found near the last box before the loss (accept_near).
  enum class Detection { kPending, kConfirmed, kNearLast };
  // `last`: the last box before the loss.
  Detection detect(const Box& b, const Box& last);

  // Centres of tiles covering the image, row by row, tiles 2 * half apart
  // at most (public for tests).
  static std::vector<cv::Point2d> scan_tiles(cv::Size image, cv::Point2d half);

 private:
  std::size_t frames_to_max() const;

  RedetectionParams p_;
  std::size_t lost_frames_ = 0;
  std::optional<Box> pending_;
  int confirmed_ = 0;
  int misses_since_pending_ = 0;
};

}  // namespace ilnet::track
