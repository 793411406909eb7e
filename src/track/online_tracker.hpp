#pragma once
// What ILNET and MDNet_N share (paper IV.A, IV.D): a backbone, the two heads
// and their learner, and the frame memory with MDNet's update schedule.
#include <deque>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "box_regressor.hpp"
#include "cnn_trackers.hpp"
#include "ilnet/backbone.hpp"
#include "learner.hpp"
#include "patch_features.hpp"
#include "sample_store.hpp"
#include "samples.hpp"
#include "scale_filter.hpp"
#include "stage_timer.hpp"

namespace ilnet::track {

class OnlineTracker : public Tracker, public TrackerDiagnostics {
 public:
  // Makes a backbone of `model` (null: loads the one p names) and builds its
  // plans for the (input size, batch) pairs in `warm`, so that the first
  // frame pays for tracking, not for model loading.
  OnlineTracker(const OnlineParams& p, std::uint64_t seed, bool localisation,
                const std::vector<std::pair<int, int>>& warm, std::shared_ptr<const Model> model);

  bool provides_score() const override { return true; }
  const TrackerDiagnostics* diagnostics() const override { return this; }
  StageTimes stage_times() const override { return times_; }
  bool has_size_profile() const override { return true; }

 protected:
  // Checks the box and resets everything but the backbone and the stage
  // times (the caller clears those before timing the first frame).
  void begin(const cv::Mat& frame, const Box& box);

  // Adds a frame's samples to the memory, dropping the oldest beyond
  // long_term_frames (and negatives beyond short_term_frames).
  void remember(FrameMemory m);

  // Paper IV.D / MDNet: short-term update when the score drops below the
  // threshold (positives of the last 20 frames), long-term every 10 frames
  // (positives of the last 100); negatives always of the last 20.
  void schedule_update(double score);

  // `box` moved by the box regressor given its feature (online_.box_regression
  // and a trained regressor), else `box` itself; kept inside the image.
  Box regressed(const Box& box, const float* feature) const;
  // Runs the scale filter (online_.scale_filter) at the located `box`'s
  // centre, learning this frame if `learn`, and returns `box` given its size
  // (centre kept; aspect kept too unless scale_filter_aspect, which gives
  // the filter's); with kTracked box_ is sized the same way. Without the
  // filter: `box`, nothing changed. (The filter's first frame is learnt in
  // begin(), so it is timed within stage::kFirstFrameTrainingData.)
  Box filter_size(const cv::Mat& frame, const Box& box, bool learn);

  // TrackerDiagnostics::size_profile's boxes about `at`, and the object
  // head's scores of their features (in that order).
  static std::vector<Box> size_profile_boxes(const Box& at);
  std::vector<SizeScore> size_scores(const Samples& features) const;

  OnlineParams online_;
  std::uint64_t seed_;
  std::unique_ptr<Backbone> net_;
  int dim_ = 0;  // 9C: a patch's feature
  std::unique_ptr<PatchFeatures> features_;
  std::unique_ptr<HeadLearner> learner_;
  BoxRegressor regressor_;
  ScaleFilter scale_filter_;
  bool initialised_ = false;
  Samples scratch_;              // per-frame features
  Samples init_pos_, init_neg_;  // the first frame's training sets
  std::deque<FrameMemory> memory_;
  std::mt19937_64 rng_;
  std::size_t frame_index_ = 0;
  StageTimes times_;
  cv::Size image_;
  Box box_;       // the tracker's state: where it searches next, at what size
  Box reported_;  // the last box reported as located (box_ moved by the regressor): what a lost frame repeats
};

}  // namespace ilnet::track
