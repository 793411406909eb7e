#pragma once
// ILNET (paper Sections III-IV), internal: the search region forwarded once,
// 169 fixed-spacing candidates moved by the localisation head, a fine step
// and every training sample by feature-map interpolation. The tracker's
// first frame, per-frame control and training samples are in
// ilnet_tracker.cpp; its candidates (IV.C: the coarse grid, the fine step)
// and the size profile in ilnet_candidates.cpp.
#include <string>
#include <utility>
#include <vector>

#include "drift_control.hpp"
#include "feature_region.hpp"
#include "first_frame_maps.hpp"
#include "online_tracker.hpp"
#include "redetection.hpp"

namespace ilnet::track {

class IlnetTracker : public OnlineTracker {
 public:
  IlnetTracker(const IlnetParams& p, std::uint64_t seed, std::shared_ptr<const Model> model);
  std::string name() const override { return "ilnet"; }
  std::vector<ScoreMap> score_maps() const override { return maps_; }
  std::vector<SizeScore> size_profile(const cv::Mat& frame, const Box& at) const override;

  void init(const cv::Mat& frame, const Box& box) override;
  TrackResult update(const cv::Mat& frame) override;

 private:
  // A frame without the target: the last located box again, a short-term
  // update; `missed`: no confident detection (else one awaits confirmation).
  TrackResult lost_frame(double score, bool missed);

  // Drift control (IlnetParams::trusted_search): while the box that a
  // re-detection found is held away from the last trusted box, the place of
  // that box is searched as well, and its candidates replace this frame's
  // when they score higher (with trusted_place_first: whenever it has any).
  void search_trusted_place(const cv::Mat& frame, ScaleSpace& space, std::vector<Box>& moved, float& margin);

  // The coarse grid's radius in cells for a search input: 6 (13 x 13) at
  // search_input, one more per 32 pixels of widening.
  int grid_radius(int input) const { return p_.grid_radius + (input - p_.search_input) / 32; }

  static RedetectionParams redetection_params(const IlnetParams& p);

  // Close negatives at other scales, from the smaller maps: a sixth as many.
  int scaled_close_negatives() const { return p_.init_close_negatives / 6; }

  // Features of candidates (into the scratch buffer) and of training samples
  // (into `out`): interpolated from `space`, or, for the swap ablation
  // (forward_candidates, forward_fine_candidates / forward_samples),
  // forwarded as 107x107 patches.
  const Samples& candidate_features(const ScaleSpace& space, const std::vector<Box>& boxes, bool forwarded) {
    scratch_.clear();
    features_of(space, boxes, forwarded, scratch_);
    return scratch_;
  }
  void sample_features(const ScaleSpace& space, const std::vector<Box>& boxes, Samples& out) {
    features_of(space, boxes, p_.forward_samples, out);
  }
  // Training samples spread over the phases: box i from phases[i % n] where
  // that covers it, else from phases[0] (the boxes were drawn inside it).
  void sample_features(const Phases& phases, const std::vector<Box>& boxes, Samples& out);
  void features_of(const ScaleSpace& space, const std::vector<Box>& boxes, bool forwarded, Samples& out) {
    if (forwarded) features_->forward(*frame_, boxes, p_.far_negative_batch, out);
    else features_->interpolate(space, boxes, out);
  }

  // IV.C: the whole search region forwarded once (its map added to `space`);
  // of the 13 x 13 fixed-spacing candidates (or gaussian_candidates drawn as
  // MDNet draws them, for the ablation), the best object ones (at most
  // coarse_top), each moved as the localisation head says; and the best
  // candidate's margin. Without object candidates, the `fallback` best
  // candidates instead (IlnetParams::coarse_fallback; 0: none).
  std::pair<std::vector<Box>, float> coarse_candidates(const cv::Mat& frame, const Redetection::Search& search,
                                                      ScaleSpace& space, const char* map_name, int fallback = 0);

  // The moved object patch that overlaps the others most: the coarse location.
  static Box coarse_location(const std::vector<Box>& moved);

  // IV.C fine step: maps at 1/fine_scale and fine_scale around the coarse
  // location (added to `space`), fine_grid^2 displaced and rescaled boxes;
  // the mean of the fine_top best and their mean margin. With
  // fine_maps_alike, the samples are scored on those two maps and a third
  // at scale 1, apart from `space`, whose scale 1 stays the search map.
  std::pair<Box, double> fine_step(const cv::Mat& frame, const Box& coarse, ScaleSpace& space);

  // A score map of this frame: the object probability of candidate k at
  // cells[k] of a rows x cols grid over `area`.
  void add_map(const std::string& name, int rows, int cols, const std::vector<cv::Point>& cells,
               const std::vector<float>& margins, const Box& area);

  // Localisation samples (localisation.hpp), up to per_class of each class, labelled.
  void localisation_samples(const Phases& phases, const Box& target, int per_class, Samples& out);

  // IV.D: training samples of this frame, all by interpolation.
  void collect(const ScaleSpace& space);

  IlnetParams p_;
  const cv::Mat* frame_ = nullptr;  // the frame init() or update() is working on
  std::vector<Box> object_candidates_;  // this frame's coarse candidates scored as the object
  std::vector<ScoreMap> maps_;          // this frame's candidate scores (score_maps())
  Samples init_loc_;  // the first frame's localisation samples
  Redetection redetection_;
  double cell_jump_ = 16;  // network pixels between cells of the backbone
  DriftControl drift_;     // which frames store samples; held after a re-detection
};

}  // namespace ilnet::track
