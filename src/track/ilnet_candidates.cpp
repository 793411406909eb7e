// ILNET's candidates (paper IV.C): the coarse grid scored on the search
// region's map and moved by the localisation head, and the fine step's
// displaced and rescaled samples around the coarse location; and the size
// profile (TrackerDiagnostics::size_profile), scored as they are.
#include <algorithm>
#include <cmath>
#include <random>

#include "box_ops.hpp"
#include "ilnet_tracker.hpp"
#include "localisation.hpp"

namespace ilnet::track {

void IlnetTracker::search_trusted_place(const cv::Mat& frame, ScaleSpace& space, std::vector<Box>& moved,
                                        float& margin) {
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

std::pair<std::vector<Box>, float> IlnetTracker::coarse_candidates(const cv::Mat& frame,
                                                                   const Redetection::Search& search,
                                                                   ScaleSpace& space, const char* map_name,
                                                                   int fallback) {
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

Box IlnetTracker::coarse_location(const std::vector<Box>& moved) {
  std::size_t best = 0;
  double best_overlap = -1;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    double o = 0;
    for (std::size_t j = 0; j < moved.size(); ++j) o += iou(moved[i], moved[j]);
    if (o > best_overlap) best_overlap = o, best = i;
  }
  return moved[best];
}

std::pair<Box, double> IlnetTracker::fine_step(const cv::Mat& frame, const Box& coarse, ScaleSpace& space) {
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

void IlnetTracker::add_map(const std::string& name, int rows, int cols, const std::vector<cv::Point>& cells,
             const std::vector<float>& margins, const Box& area) {
  ScoreMap m{name, cv::Mat(rows, cols, CV_32F, cv::Scalar(std::nanf(""))), area};
  for (std::size_t k = 0; k < cells.size(); ++k) m.probability.at<float>(cells[k]) = float(probability_of(margins[k]));
  maps_.push_back(std::move(m));
}

std::vector<SizeScore> IlnetTracker::size_profile(const cv::Mat& frame, const Box& at) const {
  if (!initialised_ || !at.valid()) return {};
  // Maps bracketing the profile's sizes (0.746 .. 1.340), about 15% apart,
  // each a 139 px region as the fine step's.
  ScaleSpace sizes(at.w, at.h);
  for (auto& r : forward_regions(*net_, frame, {at.center_x(), at.center_y()}, at.w, at.h,
                                 {0.74, 0.86, 1.0, 1.16, 1.35}, {p_.map_input, p_.map_input}))
    sizes.add(std::move(r));
  const auto boxes = size_profile_boxes(at);
  for (const Box& b : boxes)
    if (!sizes.covers(b)) return {};
  Samples features(dim_);
  features_->interpolate(sizes, boxes, features);
  return size_scores(features);
}

}  // namespace ilnet::track
