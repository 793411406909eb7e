// MDNet_N (paper IV): MDNet without offline training, every candidate and
// training patch forwarded on its own.
#include "box_ops.hpp"
#include "ilnet/error.hpp"
#include "online_tracker.hpp"

namespace ilnet::track {

namespace {

class MdnetTracker : public OnlineTracker {
 public:
  MdnetTracker(const MdnetParams& p, std::uint64_t seed, std::shared_ptr<const Model> model)
      : OnlineTracker(p, seed, false, {{kPatchInput, p.batch_forward}}, std::move(model)), p_(p) {
    init_pos_.reserve_touched(p_.init_positives);
    init_neg_.reserve_touched(p_.init_negatives);
    learner_->reserve_negatives(p_.init_negatives);
  }
  std::string name() const override { return "mdnet"; }
  std::vector<SizeScore> size_profile(const cv::Mat& frame, const Box& at) const override {
    if (!initialised_ || !at.valid()) return {};
    Samples features(dim_);
    features_->forward(frame, size_profile_boxes(at), p_.batch_forward, features);
    return size_scores(features);
  }

  void init(const cv::Mat& frame, const Box& box) override {
    times_.clear();
    StageTimer total(times_, stage::kFirstFrame);
    StageLaps part(times_, stage::kFirstFrameTrainingData);
    begin(frame, box);
    trans_ = p_.candidate_trans;
    Samples &pos = init_pos_, &neg = init_neg_;
    pos.clear(), neg.clear();
    features_->forward(frame, draw_samples(box_, p_.init_positives, online_.positives, image_, rng_), p_.batch_forward,
                       pos);
    auto neg_boxes = draw_samples(box_, p_.init_negatives / 2, p_.near_negatives, image_, rng_);
    const auto whole = draw_samples(box_, p_.init_negatives / 2, p_.whole_negatives, image_, rng_);
    neg_boxes.insert(neg_boxes.end(), whole.begin(), whole.end());
    features_->forward(frame, neg_boxes, p_.batch_forward, neg);
    RowSet pos_rows, neg_rows;
    pos_rows.add(pos), neg_rows.add(neg);
    part.next(stage::kFirstFrameObjectHead);
    learner_->train_object(pos_rows, neg_rows, p_.init_iterations, online_.init_sgd, rng_);
    if (online_.box_regression) {
      part.next(stage::kFirstFrameBoxRegression);
      const auto boxes = draw_samples(box_, online_.box_regression_samples, online_.box_regression_rule, image_, rng_);
      Samples feats(dim_);
      features_->forward(frame, boxes, p_.batch_forward, feats);
      regressor_.fit(feats, boxes, box_);
    }
    part.next(stage::kFirstFrameTrainingData);  // the samples kept
    FrameMemory m(dim_);
    m.positives.append(pos, online_.first_frame_positives_kept);
    m.negatives.append(neg, online_.first_frame_negatives_kept);
    remember(std::move(m));
  }

  TrackResult update(const cv::Mat& frame) override {
    if (!initialised_) throw Error("mdnet: update() called before init()");
    StageTimer total(times_, stage::kFrames);
    ++frame_index_;
    std::vector<Box> candidates;
    std::vector<float> obj;
    {
      StageTimer t(times_, stage::kCandidates);
      candidates = draw_samples(box_, p_.candidates, {SampleKind::kGaussian, trans_, p_.candidate_scale}, image_, 0.0,
                                1.0, rng_);
      if (candidates.empty()) candidates.push_back(box_);
      scratch_.clear();
      features_->forward(frame, candidates, p_.batch_forward, scratch_);
      obj = learner_->object_margin(scratch_);
    }
    const auto [mean, margin] = mean_of_best(candidates, obj, p_.top);
    const double score = probability_of(margin);
    TrackResult result;
    result.score = score;
    result.located = score > online_.success_threshold;
    if (result.located) {
      box_ = clamp_box(mean, image_);
      reported_ = box_;
      if (online_.box_regression) {
        scratch_.clear();
        features_->forward(frame, {box_}, 1, scratch_);
        reported_ = regressed(box_, scratch_.row(0));
      }
      // Before the samples are drawn: with kTracked they follow its size.
      reported_ = filter_size(frame, reported_, true);
      trans_ = p_.candidate_trans;
      StageTimer t(times_, stage::kTrainingData);
      FrameMemory m(dim_);
      features_->forward(frame, draw_samples(box_, p_.update_positives, online_.positives, image_, rng_),
                         p_.batch_forward, m.positives);
      features_->forward(frame, draw_samples(box_, p_.update_negatives, p_.update_negative_rule, image_, rng_),
                         p_.batch_forward, m.negatives);
      remember(std::move(m));
    } else {
      trans_ = std::min(trans_ * 1.1, p_.candidate_trans_limit);  // widen the search, as MDNet does
    }
    result.box = reported_;
    schedule_update(score);
    return result;
  }

 private:
  MdnetParams p_;
  double trans_ = 0.6;
};

}  // namespace

std::unique_ptr<Tracker> make_mdnet(const MdnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model) {
  return std::make_unique<MdnetTracker>(params, seed, std::move(model));
}

}  // namespace ilnet::track
