#pragma once
// ILNET's drift control (issue #9; IlnetParams::max_update_jump, jump_hold,
// trusted_search): which located frames may teach the heads, judged by the
// box's jump from the last box judged trusted, and whether the tracker is
// held on a box that a re-detection found away from that box.
#include "box_ops.hpp"
#include "ilnet/box.hpp"

namespace ilnet::track {

class DriftControl {
 public:
  // max_jump: widths (and heights) a centre may move from the box it is
  // judged by (0: any jump); hold: located frames a jump stays untrusted
  // unless back within max_jump of the trusted box (0: only the jump's own
  // frame, judged from the last box).
  DriftControl(double max_jump, int hold) : max_jump_(max_jump), hold_(hold) {}

  // A new target: `box` is trusted.
  void reset(const Box& box) { trusted_ = box, held_frames_ = 0, after_loss_ = false; }
  // A re-detection ended a loss: until a box is trusted again, the tracker
  // is held on what it found.
  void reacquired() { after_loss_ = true; }
  // Whether this frame's box may teach the heads (`last`: the previous
  // frame's). After hold frames away from the trusted box the new place is
  // accepted: trusted from then on.
  bool trusts(const Box& box, const Box& last) {
    if (max_jump_ <= 0) return trusted_ = box, after_loss_ = false, true;
    const Box& from = hold_ > 0 ? trusted_ : last;
    const double jump = jump_in_sizes(from, box);
    if (jump > max_jump_ && (hold_ <= 0 || held_frames_++ < hold_)) return false;
    trusted_ = box, held_frames_ = 0, after_loss_ = false;
    return true;
  }
  const Box& trusted_box() const { return trusted_; }
  // Held on a box that a re-detection found away from the trusted box.
  bool held_after_loss() const { return after_loss_; }

 private:
  double max_jump_;
  int hold_;
  Box trusted_;
  int held_frames_ = 0;      // located frames away from the trusted box
  bool after_loss_ = false;  // see held_after_loss()
};

}  // namespace ilnet::track
