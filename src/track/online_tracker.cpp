#include "online_tracker.hpp"

#include <cmath>

#include "box_ops.hpp"

namespace ilnet {

std::vector<double> size_profile_factors() {
  std::vector<double> factors;
  for (int k = -6; k <= 6; ++k) factors.push_back(std::pow(1.05, k));
  return factors;
}

}  // namespace ilnet

namespace ilnet::track {

OnlineTracker::OnlineTracker(const OnlineParams& p, std::uint64_t seed, bool localisation,
                             const std::vector<std::pair<int, int>>& warm, std::shared_ptr<const Model> model)
    : online_(p), seed_(seed), regressor_(p.box_regression_alpha) {
  if (!model) model = load_model(online_.backbone, online_.backbone_model, online_.models_dir);
  online_.backbone = model->info().name;
  net_ = model->new_backbone();
  for (auto [size, batch] : warm)
    net_->forward(std::vector<cv::Mat>(batch, cv::Mat(size, size, CV_8UC3, cv::Scalar::all(0))));
  features_ = std::make_unique<PatchFeatures>(*net_);
  dim_ = features_->dim();
  scratch_.dim = init_pos_.dim = init_neg_.dim = dim_;
  learner_ = std::make_unique<HeadLearner>(online_.learner, dim_, seed_, localisation, online_.init_sgd);
}

void OnlineTracker::begin(const cv::Mat& frame, const Box& box) {
  check_init_box(box, frame.cols, frame.rows, "initial box");
  rng_.seed(seed_);
  memory_.clear();
  frame_index_ = 0;
  features_->reset();
  image_ = frame.size();
  box_ = reported_ = clamp_box(box, image_);
  learner_->reset(seed_);
  regressor_.reset();
  if (online_.scale_filter != ScaleFilterUse::kOff) {
    ScaleFilterParams sp;
    sp.learning_rate = online_.scale_filter_rate;
    sp.aspect = online_.scale_filter_aspect;
    sp.sub_level = online_.scale_filter_sub_level;
    scale_filter_ = ScaleFilter(sp);
    scale_filter_.init(frame, box_);
  }
  initialised_ = true;
}

std::vector<Box> OnlineTracker::size_profile_boxes(const Box& at) {
  std::vector<Box> boxes;
  for (double f : size_profile_factors()) boxes.push_back(box_at_centre(at.center_x(), at.center_y(), at.w * f, at.h * f));
  return boxes;
}

std::vector<SizeScore> OnlineTracker::size_scores(const Samples& features) const {
  const auto margins = learner_->object_margin(features);
  const auto factors = size_profile_factors();
  std::vector<SizeScore> scores;
  for (std::size_t i = 0; i < margins.size() && i < factors.size(); ++i) scores.push_back({factors[i], margins[i]});
  return scores;
}

Box OnlineTracker::filter_size(const cv::Mat& frame, const Box& box, bool learn) {
  if (online_.scale_filter == ScaleFilterUse::kOff) return box;
  StageTimer t(times_, stage::kScaleFilter);
  const cv::Size2d size = scale_filter_.track(frame, {box.center_x(), box.center_y()}, learn);
  auto sized = [&](const Box& b) {  // the filter's aspect, or b's at the filter's area
    double w = size.width, h = size.height;
    if (!online_.scale_filter_aspect) w = std::sqrt(size.area() * b.w / b.h), h = size.area() / w;
    return clamp_box(box_at_centre(b.center_x(), b.center_y(), w, h), image_);
  };
  if (online_.scale_filter == ScaleFilterUse::kTracked) box_ = sized(box_);
  return sized(box);
}

Box OnlineTracker::regressed(const Box& box, const float* feature) const {
  if (!online_.box_regression || !regressor_.trained()) return box;
  const BoxOffsets o =
      regressor_.predict(feature, online_.box_regression_max_shift, std::log(online_.box_regression_max_scale));
  return keep_inside(apply_offsets(box, o), image_);
}

void OnlineTracker::remember(FrameMemory m) {
  m.frame = frame_index_;
  memory_.push_back(std::move(m));
  // With keep_first_frame the first frame stays at the front, beyond the count.
  const bool keep_front = online_.keep_first_frame && memory_.front().frame == 0;
  while (memory_.size() > std::size_t(online_.long_term_frames) + keep_front)
    memory_.erase(memory_.begin() + keep_front);
  // Negatives are only ever drawn from the short-term window: free older ones.
  const std::size_t newest = memory_.back().frame;
  for (auto& f : memory_)
    if (newest - f.frame >= std::size_t(online_.short_term_frames)) f.negatives = Samples(dim_);
}

void OnlineTracker::schedule_update(double score) {
  const bool short_term = score < online_.success_threshold;
  if (!short_term && frame_index_ % online_.long_term_interval != 0) return;
  StageTimer t(times_, stage::kUpdate);
  RowSet pos, neg, loc;
  const std::size_t newest = memory_.empty() ? 0 : memory_.back().frame;
  for (const auto& m : memory_) {
    const std::size_t age = newest - m.frame;
    const bool kept_first = online_.keep_first_frame && m.frame == 0;
    if (!short_term || age < std::size_t(online_.short_term_frames) || kept_first)
      pos.add(m.positives), loc.add(m.localisation);
    if (age < std::size_t(online_.short_term_frames)) neg.add(m.negatives);
  }
  learner_->train_object(pos, neg, online_.update_iterations, online_.update_sgd, rng_);
  learner_->train_localisation(loc, online_.update_iterations, online_.update_sgd, rng_);
}

}  // namespace ilnet::track
