// ILNET and MDNet_N (paper Sections III-IV).
#include "cnn_trackers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <numeric>

#include "feature_region.hpp"
#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"

namespace ilnet::track {

namespace {

using Clock = std::chrono::steady_clock;

// Adds the wall time of its scope to one stage.
class StageTimer {
 public:
  StageTimer(StageTimes& times, const char* stage) : times_(times), stage_(stage), start_(Clock::now()) {}
  ~StageTimer() { times_[stage_] += std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  StageTimes& times_;
  const char* stage_;
  Clock::time_point start_;
};

// The paper's Table I rows.
constexpr const char* kCandidates = "candidate_processing";
constexpr const char* kTrainingData = "training_data_processing";
constexpr const char* kUpdate = "network_update";
constexpr const char* kFirstFrame = "first_frame_training";
constexpr const char* kFrames = "frame_processing";

// Rows of equal-length feature vectors. Buffers are cleared, not freed,
// between uses: first touches of fresh memory cost up to 3 ms per MB on
// virtual machines, as much as the arithmetic that fills it.
struct Samples {
  int dim = 0;
  std::vector<float> rows;
  std::vector<int> labels;  // localisation class per row (localisation samples)
  explicit Samples(int d = 0) : dim(d) {}
  std::size_t count() const { return dim ? rows.size() / dim : 0; }
  const float* row(std::size_t i) const { return rows.data() + i * dim; }
  void clear() { rows.clear(), labels.clear(); }
  // Room for n more rows; returns the first.
  float* grow(std::size_t n) {
    rows.resize(rows.size() + n * dim);
    return rows.data() + rows.size() - n * dim;
  }
  // Capacity for n rows, its memory touched now rather than while tracking.
  void reserve_touched(std::size_t n) {
    rows.resize(std::max(rows.size(), n * dim));
    labels.reserve(n);
    clear();
  }
  void append(const Samples& o, std::size_t limit = SIZE_MAX) {
    dim = o.dim;
    const std::size_t n = std::min(o.count(), limit);
    rows.insert(rows.end(), o.rows.begin(), o.rows.begin() + n * o.dim);
    labels.insert(labels.end(), o.labels.begin(), o.labels.begin() + std::min(n, o.labels.size()));
  }
};

// A training set: rows of Samples kept elsewhere, by reference.
struct RowSet {
  std::vector<const float*> rows;
  std::vector<int> labels;
  std::size_t count() const { return rows.size(); }
  void add(const Samples& s, std::size_t limit = SIZE_MAX) {
    const std::size_t n = std::min(s.count(), limit);
    for (std::size_t i = 0; i < n; ++i) rows.push_back(s.row(i));
    labels.insert(labels.end(), s.labels.begin(), s.labels.begin() + std::min(n, s.labels.size()));
  }
};

struct FrameMemory {
  explicit FrameMemory(int dim) : positives(dim), negatives(dim), localisation(dim) {}
  std::size_t frame = 0;
  Samples positives, negatives, localisation;
};

// MDNet keeps boxes at least 10 px and their centres inside the image.
Box clamp_box(Box b, cv::Size image) {
  b.w = std::clamp(b.w, 10.0, double(image.width));
  b.h = std::clamp(b.h, 10.0, double(image.height));
  const double cx = std::clamp(b.center_x(), 0.0, image.width - 1.0);
  const double cy = std::clamp(b.center_y(), 0.0, image.height - 1.0);
  return box_at_centre(cx, cy, b.w, b.h);
}

// ILNET's candidates stay inside the image up to a tenth of their size, and
// its boxes wholly (py-MDNet's `valid` sampling): a patch mostly off the
// frame is grey padding, which the object head can score high, and the
// tracker would park in a corner, sure of itself.
bool inside_image(const Box& b, cv::Size image) {
  const double sx = 0.1 * b.w + 1e-6, sy = 0.1 * b.h + 1e-6;
  return b.x >= -sx && b.y >= -sy && b.x + b.w <= image.width + sx && b.y + b.h <= image.height + sy;
}

Box keep_inside(Box b, cv::Size image) {
  b = clamp_box(b, image);
  const double cx = std::clamp(b.center_x(), b.w / 2, image.width - b.w / 2);
  const double cy = std::clamp(b.center_y(), b.h / 2, image.height - b.h / 2);
  return box_at_centre(cx, cy, b.w, b.h);
}

double probability_of(double margin) { return 1.0 / (1.0 + std::exp(-margin)); }

// The mean of the k highest-scoring boxes, and the probability of their mean
// logit margin (MDNet / ILNET's final box and confidence).
std::pair<Box, double> mean_of_best(const std::vector<Box>& boxes, const std::vector<float>& margin, std::size_t k) {
  std::vector<std::size_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  k = std::min(k, order.size());
  std::partial_sort(order.begin(), order.begin() + k, order.end(),
                    [&](std::size_t a, std::size_t b) { return margin[a] > margin[b]; });
  Box m{0, 0, 0, 0};
  double score = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const Box& b = boxes[order[i]];
    m.x += b.x / k, m.y += b.y / k, m.w += b.w / k, m.h += b.h / k;
    score += margin[order[i]] / double(k);
  }
  return {m, probability_of(score)};
}

class OnlineTracker : public Tracker {
 public:
  // Loads the backbone and builds its plans for the input sizes the tracker
  // uses, so that the first frame pays for tracking, not for model loading.
  OnlineTracker(const OnlineParams& p, std::uint64_t seed, bool localisation, std::vector<std::pair<int, int>> warm)
      : online_(p), seed_(seed), with_localisation_(localisation) {
    net_ = load_backbone(online_.backbone, online_.backbone_model);
    for (auto [size, batch] : warm) net_->forward(std::vector<cv::Mat>(batch, cv::Mat(size, size, CV_8UC3, cv::Scalar::all(0))));
    dim_ = 9 * net_->info().channels;
    scratch_.dim = init_pos_.dim = init_neg_.dim = dim_;
    object_ = std::make_unique<Mlp>(dim_, 2, seed_ * 2 + 1);
    if (with_localisation_) localisation_ = std::make_unique<Mlp>(dim_, 5, seed_ * 2 + 2);
    // The heads' kernels for the training batch sizes, built once here.
    const std::size_t pool = std::size_t(std::max(online_.negative_candidates, 1));
    std::vector<float> zeros(pool * dim_, 0.f);
    std::vector<int> labels(pool, 0);
    std::vector<const float*> rows(pool, zeros.data());
    object_->ranking_margin(rows.data(), int(pool), 1);
    object_->train_step(zeros.data(), labels.data(), online_.batch_positives + online_.batch_negatives, online_.init_sgd);
    if (localisation_) localisation_->train_step(zeros.data(), labels.data(), online_.batch_localisation, online_.init_sgd);
  }

  bool provides_score() const override { return true; }
  bool randomised() const override { return true; }
  StageTimes stage_times() const override { return times_; }

 protected:
  // Resets everything but the backbone and the stage times (the caller
  // clears those before timing the first frame).
  void begin(const cv::Mat& frame, const Box& box) {
    check_init_box(box, frame.cols, frame.rows, "initial box");
    rng_.seed(seed_);
    memory_.clear();
    frame_index_ = 0;
    feature_scale_ = 0;
    image_ = frame.size();
    box_ = clamp_box(box, image_);
    object_->reset(seed_ * 2 + 1);
    if (localisation_) localisation_->reset(seed_ * 2 + 2);
    initialised_ = true;
  }

  // Appends to `s` the features of patches forwarded as 107x107 crops
  // (MDNet's way), `batch` at a time: the 3x3 grid at the crop's centre.
  void forward_patches(const cv::Mat& frame, const std::vector<Box>& boxes, int batch, Samples& s) {
    const std::size_t first_row = s.count();
    float* out = s.grow(boxes.size());
    const cv::Size input(kPatchInput, kPatchInput);
    const cv::Point2d first = net_->cell_center(0, 0, input);
    const double jump = net_->cell_center(0, 1, input).x - first.x;
    for (std::size_t start = 0; start < boxes.size(); start += batch) {
      const std::size_t end = std::min(boxes.size(), start + batch);
      std::vector<cv::Mat> crops;
      std::vector<Region> regions(end - start);
      for (std::size_t i = start; i < end; ++i) {
        Region& r = regions[i - start];
        r.center = {boxes[i].center_x(), boxes[i].center_y()};
        r.sx = kTargetPixels / boxes[i].w, r.sy = kTargetPixels / boxes[i].h;
        r.input = input, r.first = first, r.jump = jump;
        crops.push_back(crop(frame, r.center, r.sx, r.sy, input));
      }
      auto maps = net_->forward(crops);
      for (std::size_t i = start; i < end; ++i) {
        Region& r = regions[i - start];
        r.map = std::move(maps[i - start]);
        r.patch_feature(r.center.x, r.center.y, out + i * s.dim);
      }
    }
    scale_features(s, first_row);
  }

  // Appends to `s` the features of `boxes` interpolated from `space`.
  void interpolate(const ScaleSpace& space, const std::vector<Box>& boxes, Samples& s) {
    const std::size_t first_row = s.count();
    float* out = s.grow(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) space.feature(boxes[i], out + i * s.dim);
    scale_features(s, first_row);
  }

  // The features of `boxes` in the per-frame scratch buffer.
  const Samples& interpolated(const ScaleSpace& space, const std::vector<Box>& boxes) {
    scratch_.clear();
    interpolate(space, boxes, scratch_);
    return scratch_;
  }

  // Features are divided by the RMS of the first frame's, so one set of
  // learning rates serves backbones of very different activation ranges.
  void scale_features(Samples& s, std::size_t first_row) {
    float* begin = s.rows.data() + first_row * s.dim;
    const std::size_t n = s.rows.size() - first_row * s.dim;
    if (feature_scale_ <= 0) {
      double sum = 0;
      for (std::size_t i = 0; i < n; ++i) sum += double(begin[i]) * begin[i];
      feature_scale_ = n == 0 ? 1.0 : 1.0 / std::sqrt(sum / n + 1e-12);
    }
    const float scale = float(feature_scale_);
    for (std::size_t i = 0; i < n; ++i) begin[i] *= scale;
  }

  // Object-vs-background logit margin: > 0 means probability > 0.5.
  std::vector<float> object_margin(const Samples& s) const {
    return s.count() ? object_->margin(s.rows.data(), int(s.count()), 1) : std::vector<float>();
  }

  // MDNet's training loop with hard negative mining: each iteration 32
  // positives and the 96 highest-scoring of 1024 negatives.
  void train_object(const RowSet& pos, const RowSet& neg, int iterations, const SgdParams& sgd) {
    if (!pos.count() || !neg.count()) return;
    std::vector<const float*> pos_rows = pos.rows, neg_rows = neg.rows;
    std::shuffle(pos_rows.begin(), pos_rows.end(), rng_);
    std::shuffle(neg_rows.begin(), neg_rows.end(), rng_);
    std::size_t pos_at = 0, neg_at = 0;
    const std::size_t n_cand = std::min<std::size_t>(online_.negative_candidates, neg.count());
    const std::size_t n_neg = std::min<std::size_t>(online_.batch_negatives, n_cand);
    std::vector<const float*> batch_rows, candidates(n_cand);
    std::vector<int> labels;
    std::vector<std::size_t> order(n_cand);
    for (int it = 0; it < iterations; ++it) {
      batch_rows.clear();
      labels.clear();
      for (int k = 0; k < online_.batch_positives; ++k, ++pos_at) {
        batch_rows.push_back(pos_rows[pos_at % pos_rows.size()]);
        labels.push_back(1);
      }
      for (std::size_t k = 0; k < n_cand; ++k, ++neg_at) candidates[k] = neg_rows[neg_at % neg_rows.size()];
      const auto score = object_->ranking_margin(candidates.data(), int(n_cand), 1);
      std::iota(order.begin(), order.end(), 0);
      std::partial_sort(order.begin(), order.begin() + n_neg, order.end(),
                        [&](std::size_t a, std::size_t b) { return score[a] > score[b]; });
      for (std::size_t k = 0; k < n_neg; ++k) {
        batch_rows.push_back(candidates[order[k]]);
        labels.push_back(0);
      }
      object_->train_step(gather(batch_rows), labels.data(), int(labels.size()), sgd);
    }
  }

  void train_localisation(const RowSet& loc, int iterations, const SgdParams& sgd) {
    if (!localisation_ || loc.count() < 5) return;
    std::uniform_int_distribution<std::size_t> pick(0, loc.count() - 1);
    std::vector<const float*> batch_rows;
    std::vector<int> labels;
    for (int it = 0; it < iterations; ++it) {
      batch_rows.clear();
      labels.clear();
      for (int k = 0; k < online_.batch_localisation; ++k) {
        const std::size_t i = pick(rng_);
        batch_rows.push_back(loc.rows[i]);
        labels.push_back(loc.labels[i]);
      }
      localisation_->train_step(gather(batch_rows), labels.data(), int(labels.size()), sgd);
    }
  }

  // The rows copied into one contiguous mini-batch.
  const float* gather(const std::vector<const float*>& rows) {
    batch_.resize(rows.size() * dim_);
    for (std::size_t i = 0; i < rows.size(); ++i) std::copy(rows[i], rows[i] + dim_, batch_.data() + i * dim_);
    return batch_.data();
  }

  void remember(FrameMemory m) {
    m.frame = frame_index_;
    memory_.push_back(std::move(m));
    while (memory_.size() > std::size_t(online_.long_term_frames)) memory_.pop_front();
    // Negatives are only ever drawn from the short-term window: free older ones.
    const std::size_t newest = memory_.back().frame;
    for (auto& f : memory_)
      if (newest - f.frame >= std::size_t(online_.short_term_frames)) f.negatives = Samples(dim_);
  }

  // Paper IV.D / MDNet: short-term update when the score drops below the
  // threshold (positives of the last 20 frames), long-term every 10 frames
  // (positives of the last 100); negatives always of the last 20.
  void schedule_update(double score) {
    const bool short_term = score < online_.success_threshold;
    if (!short_term && frame_index_ % online_.long_term_interval != 0) return;
    StageTimer t(times_, kUpdate);
    RowSet pos, neg, loc;
    const std::size_t newest = memory_.empty() ? 0 : memory_.back().frame;
    for (const auto& m : memory_) {
      const std::size_t age = newest - m.frame;
      if (!short_term || age < std::size_t(online_.short_term_frames)) pos.add(m.positives), loc.add(m.localisation);
      if (age < std::size_t(online_.short_term_frames)) neg.add(m.negatives);
    }
    train_object(pos, neg, online_.update_iterations, online_.update_sgd);
    train_localisation(loc, online_.update_iterations, online_.update_sgd);
  }

  OnlineParams online_;
  std::uint64_t seed_;
  bool with_localisation_;
  std::unique_ptr<Backbone> net_;
  int dim_ = 0;  // 9C: a patch's feature
  std::unique_ptr<Mlp> object_, localisation_;
  bool initialised_ = false;
  Samples scratch_;            // per-frame features
  Samples init_pos_, init_neg_;  // the first frame's training sets
  std::vector<float> batch_;   // a gathered mini-batch
  std::deque<FrameMemory> memory_;
  std::mt19937_64 rng_;
  std::size_t frame_index_ = 0;
  StageTimes times_;
  cv::Size image_;
  Box box_;
  double feature_scale_ = 0;
};

// ---------------------------------------------------------------- ILNET ----

// Localisation classes: where the target sits in the patch.
enum LocClass { kUp = 0, kDown, kLeft, kRight, kMiddle };

class IlnetTracker : public OnlineTracker {
 public:
  IlnetTracker(const IlnetParams& p, std::uint64_t seed)
      : OnlineTracker(p, seed, true, {{p.search_input, 1}, {139, int(p.init_scales.size())}, {139, 2}, {kPatchInput, 8}}),
        p_(p) {
    init_loc_.dim = dim_;
    init_pos_.reserve_touched(p_.init_positives);
    init_loc_.reserve_touched(5 * p_.init_localisation_per_class);
    init_neg_.reserve_touched(p_.init_close_negatives + scaled_close_negatives() + p_.init_far_negatives);
  }
  std::string name() const override { return "ilnet"; }

  void init(const cv::Mat& frame, const Box& box) override {
    times_.clear();
    StageTimer total(times_, kFirstFrame);
    begin(frame, box);
    search_input_ = p_.search_input;
    const cv::Point2d c(box_.center_x(), box_.center_y());
    // IV.B: 139x139 maps at three fixed scales, and the search-region map.
    ScaleSpace near(box_.w, box_.h), wide(box_.w, box_.h);
    for (auto& r : forward_regions(*net_, frame, c, box_.w, box_.h, p_.init_scales, {139, 139})) near.add(std::move(r));
    wide.add(forward_regions(*net_, frame, c, box_.w, box_.h, {1.0}, {search_input_, search_input_})[0]);
    auto in_near = [&](const Box& b) { return near.covers(b); };
    auto in_wide = [&](const Box& b) { return wide.covers(b); };

    const auto pos_boxes = draw_samples(box_, p_.init_positives, {SampleKind::kGaussian, 0.1, 1.3}, image_, 0.7, 1.0,
                                        rng_, in_near);
    Samples &pos = init_pos_, &loc = init_loc_, &neg = init_neg_;
    pos.clear(), loc.clear(), neg.clear();
    interpolate(near, pos_boxes, pos);  // sets the feature scale
    localisation_samples(near, box_, p_.init_localisation_per_class, loc);
    auto close = draw_samples(box_, p_.init_close_negatives, {SampleKind::kUniform, 1.3, 0.0}, image_, 0.0, 0.5, rng_,
                              in_wide);
    const auto close_scaled = draw_samples(box_, scaled_close_negatives(), {SampleKind::kUniform, 0.4, 3.7}, image_,
                                           0.0, 0.5, rng_, in_near);
    interpolate(wide, close, neg);
    interpolate(near, close_scaled, neg);
    // Far negatives lie outside every map: forwarded as patches.
    const auto far = draw_samples(box_, p_.init_far_negatives, {SampleKind::kWhole, 0.0, 1.2}, image_, 0.0, 0.5, rng_,
                                  [&](const Box& b) { return !in_wide(b); });
    forward_patches(frame, far, 8, neg);

    RowSet pos_rows, neg_rows, loc_rows;
    pos_rows.add(pos), neg_rows.add(neg), loc_rows.add(loc);
    train_object(pos_rows, neg_rows, p_.init_iterations, online_.init_sgd);
    train_localisation(loc_rows, p_.init_iterations, online_.init_sgd);
    FrameMemory m(dim_);
    m.positives.append(pos, 50);
    m.localisation.append(loc, 50);
    m.negatives.append(neg, 200);  // close negatives come first, in random order
    remember(std::move(m));
  }

  TrackResult update(const cv::Mat& frame) override {
    if (!initialised_) throw Error("ilnet: update() called before init()");
    StageTimer total(times_, kFrames);
    ++frame_index_;
    const cv::Point2d prev(box_.center_x(), box_.center_y());
    ScaleSpace space(box_.w, box_.h);
    std::vector<Box> moved;
    {
      StageTimer t(times_, kCandidates);
      // IV.C: the whole search region forwarded once; 13 x 13 fixed-spacing candidates.
      Region region = forward_regions(*net_, frame, prev, box_.w, box_.h, {1.0}, {search_input_, search_input_})[0];
      const cv::Point2d c0 = region.cell_of(prev.x, prev.y);
      cell_jump_ = region.jump;
      const int radius = p_.grid_radius + (search_input_ - p_.search_input) / 32;
      std::vector<Box> grid;
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const cv::Point2d at = region.image_of(c0.x + dx, c0.y + dy);
          const Box candidate = box_at_centre(at.x, at.y, box_.w, box_.h);
          if (region.covers(at.x, at.y) && inside_image(candidate, image_)) grid.push_back(candidate);
        }
      space.add(std::move(region));
      const Samples& feats = interpolated(space, grid);
      const auto obj = object_margin(feats);
      std::vector<float> loc_logits(feats.count() * 5);
      localisation_->logits(feats.rows.data(), int(feats.count()), loc_logits.data());
      // Object candidates (probability > 0.5), at most the coarse_top best.
      std::vector<std::size_t> order;
      for (std::size_t i = 0; i < grid.size(); ++i)
        if (probability_of(obj[i]) > online_.success_threshold) order.push_back(i);
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return obj[a] > obj[b]; });
      if (p_.coarse_top > 0 && order.size() > std::size_t(p_.coarse_top)) order.resize(p_.coarse_top);
      for (std::size_t i : order) {
        const float* z = &loc_logits[i * 5];
        moved.push_back(move_by_class(grid[i], int(std::max_element(z, z + 5) - z)));
      }
    }
    TrackResult result;
    if (moved.empty()) {  // lost: keep the box, widen the search, short-term update
      search_input_ = std::min(p_.max_search_input, search_input_ + 64);
      result.box = box_;
      result.score = 0.0;
      result.located = false;
      schedule_update(0.0);
      return result;
    }
    search_input_ = p_.search_input;
    // The moved object patch that overlaps the others most: the coarse location.
    std::size_t best = 0;
    double best_overlap = -1;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      double o = 0;
      for (std::size_t j = 0; j < moved.size(); ++j) o += iou(moved[i], moved[j]);
      if (o > best_overlap) best_overlap = o, best = i;
    }
    const Box coarse = moved[best];
    double score;
    {
      StageTimer t(times_, kCandidates);
      // Fine step: 5x5 maps at 1.05 and 1/1.05 around the coarse location.
      for (auto& r : forward_regions(*net_, frame, {coarse.center_x(), coarse.center_y()}, box_.w, box_.h,
                                     {1.0 / p_.fine_scale, p_.fine_scale}, {139, 139}))
        space.add(std::move(r));
      // One cell of the scale-1 maps in image pixels: (16/75) (w, h).
      const double step_x = cell_jump_ * box_.w / kTargetPixels, step_y = cell_jump_ * box_.h / kTargetPixels;
      std::normal_distribution<double> normal(0.0, 0.5);
      std::vector<Box> fine;
      for (int i = 0; i < p_.fine_grid; ++i)
        for (int j = 0; j < p_.fine_grid; ++j) {
          const double fx = -p_.fine_extent + 2 * p_.fine_extent * (j + 0.5) / p_.fine_grid;
          const double fy = -p_.fine_extent + 2 * p_.fine_extent * (i + 0.5) / p_.fine_grid;
          const double s = std::pow(p_.fine_scale, std::clamp(normal(rng_), -1.0, 1.0));
          const Box b = box_at_centre(coarse.center_x() + fx * step_x, coarse.center_y() + fy * step_y, box_.w * s, box_.h * s);
          if (space.covers(b) && inside_image(b, image_)) fine.push_back(b);
        }
      if (fine.empty()) fine.push_back(coarse);
      const auto [mean, confidence] = mean_of_best(fine, object_margin(interpolated(space, fine)), p_.fine_top);
      box_ = keep_inside(mean, image_);
      score = confidence;
    }
    result.box = box_;
    result.score = score;
    result.located = true;
    if (score > online_.success_threshold) collect(space);
    schedule_update(score);
    return result;
  }

 private:
  // Close negatives at other scales, from the 139x139 maps: a sixth as many.
  int scaled_close_negatives() const { return p_.init_close_negatives / 6; }

  Box move_by_class(const Box& b, int cls) const {
    const double dx = p_.localisation_shift * b.w, dy = p_.localisation_shift * b.h;
    switch (cls) {
      case kUp:  // the target is in the upper part: move the patch up
        return {b.x, b.y - dy, b.w, b.h};
      case kDown:
        return {b.x, b.y + dy, b.w, b.h};
      case kLeft:
        return {b.x - dx, b.y, b.w, b.h};
      case kRight:
        return {b.x + dx, b.y, b.w, b.h};
      default:
        return b;
    }
  }

  // Patches whose target sits up / down / left / right / in the middle:
  // five Gaussians around shifted centres, IoU >= 0.7 with the target.
  void localisation_samples(const ScaleSpace& space, const Box& target, int per_class, Samples& out) {
    for (int cls = 0; cls < 5; ++cls) {
      // A patch holding the target in its upper part lies lower than the target.
      const Box centre = move_by_class(target, cls == kUp ? kDown : cls == kDown ? kUp : cls == kLeft ? kRight
                                                                  : cls == kRight ? kLeft : kMiddle);
      const auto boxes = draw_samples(centre, per_class, {SampleKind::kGaussian, 2 * p_.localisation_sigma, 0.5},
                                      image_, 0.0, 1.0, rng_, [&](const Box& b) {
                                        return iou(b, target) >= 0.7 && space.covers(b);
                                      });
      interpolate(space, boxes, out);
      out.labels.insert(out.labels.end(), boxes.size(), cls);
    }
  }

  // IV.D: training samples of this frame, all by interpolation.
  void collect(const ScaleSpace& space) {
    StageTimer t(times_, kTrainingData);
    auto covered = [&](const Box& b) { return space.covers(b); };
    FrameMemory m(dim_);
    interpolate(space, draw_samples(box_, p_.update_positives, {SampleKind::kGaussian, 0.1, 1.3}, image_, 0.7, 1.0,
                                    rng_, covered),
                m.positives);
    localisation_samples(space, box_, std::max(1, p_.update_localisation / 5), m.localisation);
    interpolate(space, draw_samples(box_, p_.update_negatives, {SampleKind::kUniform, 1.3, 0.0}, image_, 0.0, 0.3,
                                    rng_, covered),
                m.negatives);
    remember(std::move(m));
  }

  IlnetParams p_;
  Samples init_loc_;  // the first frame's localisation samples
  int search_input_ = 299;
  double cell_jump_ = 16;  // network pixels between cells of the backbone
};

// --------------------------------------------------------------- MDNet_N ---

class MdnetTracker : public OnlineTracker {
 public:
  MdnetTracker(const MdnetParams& p, std::uint64_t seed)
      : OnlineTracker(p, seed, false, {{kPatchInput, p.batch_forward}}), p_(p) {
    init_pos_.reserve_touched(p_.init_positives);
    init_neg_.reserve_touched(p_.init_negatives);
  }
  std::string name() const override { return "mdnet"; }

  void init(const cv::Mat& frame, const Box& box) override {
    times_.clear();
    StageTimer total(times_, kFirstFrame);
    begin(frame, box);
    trans_ = p_.candidate_trans;
    Samples &pos = init_pos_, &neg = init_neg_;
    pos.clear(), neg.clear();
    forward_patches(frame, draw_samples(box_, p_.init_positives, {SampleKind::kGaussian, 0.1, 1.3}, image_, 0.7, 1.0,
                                        rng_),
                    p_.batch_forward, pos);
    auto neg_boxes = draw_samples(box_, p_.init_negatives / 2, {SampleKind::kUniform, 1.0, 1.6}, image_, 0.0, 0.5, rng_);
    const auto whole = draw_samples(box_, p_.init_negatives / 2, {SampleKind::kWhole, 0.0, 1.2}, image_, 0.0, 0.5, rng_);
    neg_boxes.insert(neg_boxes.end(), whole.begin(), whole.end());
    forward_patches(frame, neg_boxes, p_.batch_forward, neg);
    RowSet pos_rows, neg_rows;
    pos_rows.add(pos), neg_rows.add(neg);
    train_object(pos_rows, neg_rows, p_.init_iterations, online_.init_sgd);
    FrameMemory m(dim_);
    m.positives.append(pos, 50);
    m.negatives.append(neg, 200);
    remember(std::move(m));
  }

  TrackResult update(const cv::Mat& frame) override {
    if (!initialised_) throw Error("mdnet: update() called before init()");
    StageTimer total(times_, kFrames);
    ++frame_index_;
    std::vector<Box> candidates;
    std::vector<float> obj;
    {
      StageTimer t(times_, kCandidates);
      candidates = draw_samples(box_, p_.candidates, {SampleKind::kGaussian, trans_, 1.05}, image_, 0.0, 1.0, rng_);
      if (candidates.empty()) candidates.push_back(box_);
      scratch_.clear();
      forward_patches(frame, candidates, p_.batch_forward, scratch_);
      obj = object_margin(scratch_);
    }
    const auto [mean, score] = mean_of_best(candidates, obj, p_.top);
    TrackResult result;
    result.score = score;
    result.located = score > online_.success_threshold;
    if (result.located) {
      box_ = clamp_box(mean, image_);
      trans_ = p_.candidate_trans;
      StageTimer t(times_, kTrainingData);
      FrameMemory m(dim_);
      forward_patches(frame, draw_samples(box_, p_.update_positives, {SampleKind::kGaussian, 0.1, 1.3}, image_, 0.7,
                                          1.0, rng_),
                      p_.batch_forward, m.positives);
      forward_patches(frame, draw_samples(box_, p_.update_negatives, {SampleKind::kUniform, 1.5, 1.2}, image_, 0.0,
                                          0.3, rng_),
                      p_.batch_forward, m.negatives);
      remember(std::move(m));
    } else {
      trans_ = std::min(trans_ * 1.1, p_.candidate_trans_limit);  // widen the search, as MDNet does
    }
    result.box = box_;
    schedule_update(score);
    return result;
  }

 private:
  MdnetParams p_;
  double trans_ = 0.6;
};

}  // namespace

std::unique_ptr<Tracker> make_ilnet(const IlnetParams& params, std::uint64_t seed) {
  return std::make_unique<IlnetTracker>(params, seed);
}

std::unique_ptr<Tracker> make_mdnet(const MdnetParams& params, std::uint64_t seed) {
  return std::make_unique<MdnetTracker>(params, seed);
}

}  // namespace ilnet::track
