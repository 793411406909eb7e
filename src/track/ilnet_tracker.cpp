// ILNET (paper Sections III-IV): the search region forwarded once, 169
// fixed-spacing candidates moved by the localisation head, a fine step and
// every training sample by feature-map interpolation.
#include <algorithm>
#include <cmath>

#include "box_ops.hpp"
#include "drift_control.hpp"
#include "feature_region.hpp"
#include "first_frame_maps.hpp"
#include "ilnet/error.hpp"
#include "localisation.hpp"
#include "online_tracker.hpp"
#include "redetection.hpp"

namespace ilnet::track {

namespace {

class IlnetTracker : public OnlineTracker {
 public:
  IlnetTracker(const IlnetParams& p, std::uint64_t seed, std::shared_ptr<const Model> model)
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
  std::string name() const override { return "ilnet"; }
  std::vector<ScoreMap> score_maps() const override { return maps_; }

  void init(const cv::Mat& frame, const Box& box) override {
    times_.clear();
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

  TrackResult update(const cv::Mat& frame) override {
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
    reported_ = result.box;
    result.score = reported_score;
    result.located = true;
    if (score > online_.success_threshold && trusted) collect(space);
    schedule_update(score);
    return result;
  }

 private:
  // A frame without the target: the last located box again, a short-term
  // update; `missed`: no confident detection (else one awaits confirmation).
  TrackResult lost_frame(double score, bool missed) {
    if (missed) redetection_.miss();
    TrackResult result;
    result.box = reported_;
    result.score = score;
    result.located = false;
    schedule_update(0.0);
    return result;
  }

  // Drift control (IlnetParams::trusted_search): while the box that a
  // re-detection found is held away from the last trusted box, the place of
  // that box is searched as well, and its candidates replace this frame's
  // when they score higher (with trusted_place_first: whenever it has any).
  void search_trusted_place(const cv::Mat& frame, ScaleSpace& space, std::vector<Box>& moved, float& margin) {
    const std::vector<Box> here = object_candidates_;
    ScaleSpace there(box_.w, box_.h);
    const Box& trusted = drift_.trusted_box();
    const Redetection::Search at{{trusted.center_x(), trusted.center_y()}, p_.search_input};
    auto [back, back_margin] = coarse_candidates(frame, at, there, "trusted");
    if (!back.empty() && (moved.empty() || p_.trusted_place_first || back_margin > margin))
      moved = std::move(back), margin = back_margin, space = std::move(there);
    else
      object_candidates_ = here;
  }

  // The coarse grid's radius in cells for a search input: 6 (13 x 13) at
  // search_input, one more per 32 pixels of widening.
  int grid_radius(int input) const { return p_.grid_radius + (input - p_.search_input) / 32; }

  static RedetectionParams redetection_params(const IlnetParams& p) {
    RedetectionParams r;
    r.search_input = p.search_input;
    r.max_search_input = p.max_search_input;
    r.widen_step = p.search_widen_step;
    if (p.redetection) r.confirm_frames = p.reacquire_frames, r.accept_near = p.reacquire_near;
    else r.confirm_frames = 1, r.scan = false;
    return r;
  }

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
  void sample_features(const Phases& phases, const std::vector<Box>& boxes, Samples& out) {
    if (phases.size() == 1 || p_.forward_samples) return sample_features(*phases[0], boxes, out);
    Phases from(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const ScaleSpace* s = phases[i % phases.size()];
      from[i] = s->covers(boxes[i]) ? s : phases[0];
    }
    features_->interpolate(from, boxes, out);
  }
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
                                                      ScaleSpace& space, const char* map_name, int fallback = 0) {
    StageTimer t(times_, stage::kCandidates);
    const cv::Point2d at = search.centre;
    Region region = forward_regions(*net_, frame, at, box_.w, box_.h, {1.0}, {search.input, search.input})[0];
    const cv::Point2d c0 = region.cell_of(at.x, at.y);
    cell_jump_ = region.jump;
    const int radius = grid_radius(search.input);
    std::vector<Box> grid;
    std::vector<cv::Point> cells;  // each grid candidate's (column, row) in the score map
    if (p_.gaussian_candidates > 0) {
      const SamplerParams gaussian{SampleKind::kGaussian, p_.gaussian_candidate_trans, 0.0};
      grid = draw_samples(box_at_centre(at.x, at.y, box_.w, box_.h), p_.gaussian_candidates, gaussian, image_, 0.0, 1.0,
                          rng_, [&](const Box& b) {
                            return region.covers(b.center_x(), b.center_y()) && inside_image(b, image_);
                          });
    } else {
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const cv::Point2d at = region.image_of(c0.x + dx, c0.y + dy);
          const Box candidate = box_at_centre(at.x, at.y, box_.w, box_.h);
          if (region.covers(at.x, at.y) && inside_image(candidate, image_))
            grid.push_back(candidate), cells.emplace_back(dx + radius, dy + radius);
        }
    }
    const cv::Point2d top_left = region.image_of(c0.x - radius - 0.5, c0.y - radius - 0.5);
    const cv::Point2d bottom_right = region.image_of(c0.x + radius + 0.5, c0.y + radius + 0.5);
    space.add(std::move(region));
    const Samples& feats = candidate_features(space, grid, p_.forward_candidates);
    const auto obj = learner_->object_margin(feats);
    if (!cells.empty())
      add_map(map_name, 2 * radius + 1, 2 * radius + 1, cells, obj,
              {top_left.x, top_left.y, bottom_right.x - top_left.x, bottom_right.y - top_left.y});
    std::vector<float> loc_logits(feats.count() * kLocalisationClasses);
    learner_->localisation()->logits(feats.rows.data(), int(feats.count()), loc_logits.data());
    // Object candidates (probability > 0.5), at most the coarse_top best.
    std::vector<std::size_t> order;
    object_candidates_.clear();
    for (std::size_t i = 0; i < grid.size(); ++i)
      if (probability_of(obj[i]) > online_.success_threshold) order.push_back(i), object_candidates_.push_back(grid[i]);
    const bool fall_back = order.empty() && fallback > 0;
    if (fall_back)
      for (std::size_t i = 0; i < grid.size(); ++i) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return obj[a] > obj[b]; });
    if (fall_back) order.resize(std::min(order.size(), std::size_t(fallback)));
    if (p_.coarse_top > 0 && order.size() > std::size_t(p_.coarse_top)) order.resize(p_.coarse_top);
    std::vector<Box> moved;
    for (std::size_t i : order) {
      const float* z = &loc_logits[i * kLocalisationClasses];
      const int cls = int(std::max_element(z, z + kLocalisationClasses) - z);
      moved.push_back(p_.localisation_move ? move_by_class(grid[i], cls, p_.localisation_shift) : grid[i]);
    }
    return {moved, order.empty() ? 0.f : obj[order[0]]};
  }

  // The moved object patch that overlaps the others most: the coarse location.
  static Box coarse_location(const std::vector<Box>& moved) {
    std::size_t best = 0;
    double best_overlap = -1;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      double o = 0;
      for (std::size_t j = 0; j < moved.size(); ++j) o += iou(moved[i], moved[j]);
      if (o > best_overlap) best_overlap = o, best = i;
    }
    return moved[best];
  }

  // IV.C fine step: maps at 1/fine_scale and fine_scale around the coarse
  // location (added to `space`), fine_grid^2 displaced and rescaled boxes;
  // the mean of the fine_top best and their mean margin. With
  // fine_maps_alike, the samples are scored on those two maps and a third
  // at scale 1, apart from `space`, whose scale 1 stays the search map.
  std::pair<Box, double> fine_step(const cv::Mat& frame, const Box& coarse, ScaleSpace& space) {
    StageTimer t(times_, stage::kCandidates);
    std::vector<double> scales = {1.0 / p_.fine_scale, p_.fine_scale};
    if (p_.fine_maps_alike) scales.push_back(1.0);
    ScaleSpace alike(box_.w, box_.h);
    for (auto& r : forward_regions(*net_, frame, {coarse.center_x(), coarse.center_y()}, box_.w, box_.h, scales,
                                   {p_.map_input, p_.map_input})) {
      if (p_.fine_maps_alike) alike.add(r);
      if (r.scale != 1.0) space.add(std::move(r));
    }
    const ScaleSpace& scored = p_.fine_maps_alike ? alike : space;
    // One cell of the scale-1 maps in image pixels: (16/75) (w, h).
    const double step_x = cell_jump_ * box_.w / kTargetPixels, step_y = cell_jump_ * box_.h / kTargetPixels;
    std::normal_distribution<double> normal(0.0, 0.5);
    std::vector<Box> fine;
    std::vector<cv::Point> cells;
    for (int i = 0; i < p_.fine_grid; ++i)
      for (int j = 0; j < p_.fine_grid; ++j) {
        const double fx = -p_.fine_extent + 2 * p_.fine_extent * (j + 0.5) / p_.fine_grid;
        const double fy = -p_.fine_extent + 2 * p_.fine_extent * (i + 0.5) / p_.fine_grid;
        const double s = std::pow(p_.fine_scale, std::clamp(normal(rng_), -1.0, 1.0));
        const double a = p_.fine_aspect > 1 ? std::pow(p_.fine_aspect, std::clamp(normal(rng_), -1.0, 1.0)) : 1.0;
        const Box b = box_at_centre(coarse.center_x() + fx * step_x, coarse.center_y() + fy * step_y,
                                    box_.w * s * a, box_.h * s / a);
        if (scored.covers(b) && inside_image(b, image_)) fine.push_back(b), cells.emplace_back(j, i);
      }
    if (fine.empty()) fine.push_back(coarse);
    const auto margins = learner_->object_margin(candidate_features(scored, fine, p_.forward_fine_candidates));
    if (!cells.empty())
      add_map("fine", p_.fine_grid, p_.fine_grid, cells, margins,
              {coarse.center_x() - p_.fine_extent * step_x, coarse.center_y() - p_.fine_extent * step_y,
               2 * p_.fine_extent * step_x, 2 * p_.fine_extent * step_y});
    const auto [mean, margin] = mean_of_best(fine, margins, p_.fine_top);
    return {keep_inside(mean, image_), margin};
  }

  // A score map of this frame: the object probability of candidate k at
  // cells[k] of a rows x cols grid over `area`.
  void add_map(const std::string& name, int rows, int cols, const std::vector<cv::Point>& cells,
               const std::vector<float>& margins, const Box& area) {
    ScoreMap m{name, cv::Mat(rows, cols, CV_32F, cv::Scalar(std::nanf(""))), area};
    for (std::size_t k = 0; k < cells.size(); ++k) m.probability.at<float>(cells[k]) = float(probability_of(margins[k]));
    maps_.push_back(std::move(m));
  }

  // Localisation samples (localisation.hpp), up to per_class of each class, labelled.
  void localisation_samples(const Phases& phases, const Box& target, int per_class, Samples& out) {
    const ScaleSpace& space = *phases[0];
    for (int cls = 0; cls < kLocalisationClasses; ++cls) {
      const auto boxes = localisation_patches(target, cls, per_class, p_.localisation_shift, p_.localisation_sigma,
                                              image_, rng_, [&](const Box& b) { return space.covers(b); });
      sample_features(phases, boxes, out);
      out.labels.insert(out.labels.end(), boxes.size(), cls);
    }
  }

  // IV.D: training samples of this frame, all by interpolation.
  void collect(const ScaleSpace& space) {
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

  IlnetParams p_;
  const cv::Mat* frame_ = nullptr;  // the frame init() or update() is working on
  std::vector<Box> object_candidates_;  // this frame's coarse candidates scored as the object
  std::vector<ScoreMap> maps_;          // this frame's candidate scores (score_maps())
  Samples init_loc_;  // the first frame's localisation samples
  Redetection redetection_;
  double cell_jump_ = 16;  // network pixels between cells of the backbone
  DriftControl drift_;     // which frames store samples; held after a re-detection
};

}  // namespace

std::unique_ptr<Tracker> make_ilnet(const IlnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model) {
  return std::make_unique<IlnetTracker>(params, seed, std::move(model));
}

}  // namespace ilnet::track
