// ILNET (paper Sections III-IV): the first frame (IV.B), each later frame's
// control (search, loss and re-detection, drift control, the reported box)
// and the training samples (IV.D). The candidates are in ilnet_candidates.cpp.
#include "ilnet_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "box_ops.hpp"
#include "ilnet/error.hpp"
#include "localisation.hpp"

namespace ilnet::track {

IlnetTracker::IlnetTracker(const IlnetParams& p, std::uint64_t seed, std::shared_ptr<const Model> model)
    : OnlineTracker(p, seed, true,
                    {{p.search_input, 1},
                     {p.context_negatives > 0 ? p.context_input : p.search_input, 1},
                     {p.map_input, int(p.init_scales.size())},
                     {p.map_input, 2},
                     {kPatchInput, p.far_negative_batch}},
                    std::move(model)),
      p_(p),
      redetection_(redetection_params(p)),
      drift_(p.max_update_jump, p.jump_hold) {
  init_loc_.dim = dim_;
  init_pos_.reserve_touched(p_.init_positives);
  init_loc_.reserve_touched(kLocalisationClasses * p_.init_localisation_per_class);
  const int negatives =
      p_.init_close_negatives + scaled_close_negatives() + p_.context_negatives + p_.init_far_negatives;
  init_neg_.reserve_touched(negatives);
  learner_->reserve_negatives(negatives);
}

void IlnetTracker::init(const cv::Mat& frame, const Box& box) {
  times_.clear();
  maps_.clear();  // the first frame scores no candidates (score_maps())
  StageTimer total(times_, stage::kFirstFrame);
  StageLaps part(times_, stage::kFirstFrameTrainingData);
  begin(frame, box);
  frame_ = &frame;
  redetection_.reset();
  drift_.reset(box_);
  // IV.B: maps at three fixed scales and the search-region map, at several
  // alignments (first_frame_maps.hpp).
  const FirstFrameMaps maps = forward_first_frame_maps(*net_, frame, box_, p_);
  const ScaleSpace &near = maps.near[0], &wide = maps.wide[0];
  const Phases nears = maps.nears(), wides = maps.wides();
  auto in_near = [&](const Box& b) { return near.covers(b); };
  auto in_wide = [&](const Box& b) { return wide.covers(b); };

  const auto pos_boxes = draw_samples(box_, p_.init_positives, online_.positives, image_, rng_, in_near);
  Samples &pos = init_pos_, &loc = init_loc_, &neg = init_neg_;
  pos.clear(), loc.clear(), neg.clear();
  // Maps as later frames read them (IlnetParams::init_positives_like_search,
  // init_localisation_like_search, regression_like_search): only built
  // when a parameter asks for them.
  std::vector<ScaleSpace> like;
  if (p_.init_positives_like_search || p_.init_localisation_like_search || p_.regression_like_search)
    like = maps.like_search();
  const Phases likes = FirstFrameMaps::phases_of(like);
  const Phases both = like.empty() ? nears : FirstFrameMaps::interleaved(nears, likes);
  sample_features(p_.init_positives_like_search ? both : nears, pos_boxes, pos);  // sets the feature scale
  localisation_samples(p_.init_localisation_like_search ? both : nears, box_, p_.init_localisation_per_class, loc);
  const auto close = draw_samples(box_, p_.init_close_negatives, p_.close_negatives, image_, rng_, in_wide);
  const auto close_scaled =
      draw_samples(box_, scaled_close_negatives(), p_.scaled_close_negatives, image_, rng_, in_near);
  sample_features(wides, close, neg);
  sample_features(nears, close_scaled, neg);
  ScaleSpace context(box_.w, box_.h);
  const cv::Point2d c(box_.center_x(), box_.center_y());
  if (p_.context_negatives > 0) {
    context.add(forward_regions(*net_, frame, c, box_.w, box_.h, {1.0}, {p_.context_input, p_.context_input})[0]);
    const auto boxes = draw_samples(box_, p_.context_negatives, p_.far_negatives, image_, rng_,
                                    [&](const Box& b) { return !in_wide(b) && context.covers(b); });
    sample_features({&context}, boxes, neg);
  }
  // Far negatives lie outside every map: forwarded as patches.
  const auto far = draw_samples(box_, p_.init_far_negatives, p_.far_negatives, image_, rng_, [&](const Box& b) {
    return !in_wide(b) && !(p_.context_negatives > 0 && context.covers(b));
  });
  features_->forward(frame, far, p_.far_negative_batch, neg);
  part.next(stage::kFirstFrameObjectHead);

  RowSet pos_rows, neg_rows, loc_rows;
  pos_rows.add(pos), neg_rows.add(neg), loc_rows.add(loc);
  learner_->train_object(pos_rows, neg_rows, p_.init_iterations, online_.init_sgd, rng_);
  part.next(stage::kFirstFrameLocalisationHead);
  learner_->train_localisation(loc_rows, p_.init_iterations, online_.init_sgd, rng_);
  if (online_.box_regression) {
    part.next(stage::kFirstFrameBoxRegression);
    const Phases from = maps.unturned(p_.regression_like_search ? likes : nears);
    const auto boxes = draw_samples(box_, online_.box_regression_samples, online_.box_regression_rule, image_,
                                    rng_, [&](const Box& b) { return from[0]->covers(b); });
    Samples feats(dim_);
    sample_features(from, boxes, feats);
    regressor_.fit(feats, boxes, box_);
  }
  part.next(stage::kFirstFrameTrainingData);  // the samples kept
  FrameMemory m(dim_);
  m.positives.append(pos, online_.first_frame_positives_kept);
  m.localisation.append_spread(loc, p_.first_frame_localisation_kept);  // loc is ordered by class
  m.negatives.append(neg, online_.first_frame_negatives_kept);  // close negatives come first, in random order
  remember(std::move(m));
}

TrackResult IlnetTracker::update(const cv::Mat& frame) {
  if (!initialised_) throw Error("ilnet: update() called before init()");
  StageTimer total(times_, stage::kFrames);
  ++frame_index_;
  frame_ = &frame;
  maps_.clear();
  const auto search = redetection_.next(box_, image_, [&](int input) {
    const double cells = grid_radius(input) * cell_jump_ / kTargetPixels;
    return cv::Point2d(cells * box_.w, cells * box_.h);
  });
  ScaleSpace space(box_.w, box_.h);
  const int fallback = redetection_.lost() || !p_.fine_step ? 0 : p_.coarse_fallback;
  auto [moved, coarse_margin] = coarse_candidates(frame, search, space, "coarse", fallback);
  if (p_.trusted_search && drift_.held_after_loss() && !redetection_.lost())
    search_trusted_place(frame, space, moved, coarse_margin);
  if (moved.empty()) return lost_frame(0.0, true);
  const bool fell_back = probability_of(coarse_margin) <= online_.success_threshold;
  const auto [box, margin] = p_.fine_step ? fine_step(frame, coarse_location(moved), space)
                                          : std::pair{coarse_location(moved), double(coarse_margin)};
  const double score = probability_of(margin);
  const double reported_score = probability_of(p_.confidence_slope * margin + p_.confidence_offset);
  // No coarse object candidate: only a fine step that finds one keeps the
  // frame from starting a loss.
  if (fell_back && score <= online_.success_threshold) return lost_frame(reported_score, true);
  // Lost, only a confident detection, confirmed or near the last box
  // (reacquire_near), ends the loss (with redetection off, any object
  // candidate does, at once).
  bool near_last = false;
  if (redetection_.lost()) {
    const bool confident = !p_.redetection || score > online_.success_threshold;
    if (!confident) return lost_frame(reported_score, true);
    const auto found = redetection_.detect(box, box_);
    if (found == Redetection::Detection::kPending) return lost_frame(reported_score, false);
    near_last = found == Redetection::Detection::kNearLast;
    drift_.reacquired();
  }
  // A detection accepted unconfirmed near the last box teaches nothing
  // and leaves the trusted box where it was: a target half hidden by an
  // occluder scores so, and the box may creep onto a neighbour.
  const bool trusted = !near_last && drift_.trusts(box, box_);
  box_ = box;
  TrackResult result;
  result.box = box_;
  if (online_.box_regression && space.covers(box_)) {  // its feature read as the regressor's samples were
    scratch_.clear();
    sample_features(space, {box_}, scratch_);
    result.box = regressed(box_, scratch_.row(0));
  }
  const bool stores = score > online_.success_threshold && trusted;
  // The size from the scale filter, which learns where the heads do.
  result.box = filter_size(frame, result.box, stores);
  reported_ = result.box;
  result.score = reported_score;
  result.located = true;
  if (stores) collect(space);
  schedule_update(score);
  return result;
}

TrackResult IlnetTracker::lost_frame(double score, bool missed) {
  if (missed) redetection_.miss();
  TrackResult result;
  result.box = reported_;
  result.score = score;
  result.located = false;
  schedule_update(0.0);
  return result;
}

RedetectionParams IlnetTracker::redetection_params(const IlnetParams& p) {
  RedetectionParams r;
  r.search_input = p.search_input;
  r.max_search_input = p.max_search_input;
  r.widen_step = p.search_widen_step;
  if (p.redetection) {
    r.confirm_frames = p.reacquire_frames, r.confirm_gap = p.reacquire_gap, r.accept_near = p.reacquire_near;
  } else {
    r.confirm_frames = 1, r.scan = false;
  }
  return r;
}

void IlnetTracker::sample_features(const Phases& phases, const std::vector<Box>& boxes, Samples& out) {
  if (phases.size() == 1 || p_.forward_samples) return sample_features(*phases[0], boxes, out);
  Phases from(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const ScaleSpace* s = phases[i % phases.size()];
    from[i] = s->covers(boxes[i]) ? s : phases[0];
  }
  features_->interpolate(from, boxes, out);
}

void IlnetTracker::localisation_samples(const Phases& phases, const Box& target, int per_class, Samples& out) {
  const ScaleSpace& space = *phases[0];
  for (int cls = 0; cls < kLocalisationClasses; ++cls) {
    const auto boxes = localisation_patches(target, cls, per_class, p_.localisation_shift, p_.localisation_sigma,
                                            image_, rng_, [&](const Box& b) { return space.covers(b); });
    sample_features(phases, boxes, out);
    out.labels.insert(out.labels.end(), boxes.size(), cls);
  }
}

void IlnetTracker::collect(const ScaleSpace& space) {
  StageTimer t(times_, stage::kTrainingData);
  auto covered = [&](const Box& b) { return space.covers(b); };
  FrameMemory m(dim_);
  sample_features(space, draw_samples(box_, p_.update_positives, online_.positives, image_, rng_, covered),
                  m.positives);
  localisation_samples({&space}, box_, std::max(1, p_.update_localisation / kLocalisationClasses), m.localisation);
  sample_features(space, draw_samples(box_, p_.update_negatives, p_.update_negative_rule, image_, rng_, covered),
                  m.negatives);
  if (p_.distractor_negatives) {
    std::vector<Box> distractors;
    for (const Box& b : object_candidates_)
      if (iou(b, box_) < p_.update_negative_rule.iou_max && space.covers(b)) distractors.push_back(b);
    sample_features(space, distractors, m.negatives);
  }
  remember(std::move(m));
}

std::unique_ptr<Tracker> make_ilnet(const IlnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model) {
  return std::make_unique<IlnetTracker>(params, seed, std::move(model));
}

}  // namespace ilnet::track
