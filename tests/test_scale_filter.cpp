// The DSST scale filter (src/track/scale_filter.hpp): its gradient
// histograms on patches whose gradients are known, and the filter on
// synthetic sequences whose target grows and shrinks by known factors.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "cnn_scenes.hpp"
#include "ilnet/error.hpp"
#include "ilnet/tracker.hpp"
#include "model_util.hpp"
#include "track/scale_filter.hpp"

using namespace ilnet;
using namespace ilnet::test;
using namespace ilnet::track;

namespace {

// Bins of cell (0, 0) summed over its four normalisations.
std::vector<float> cell_bins(const cv::Mat& d) {
  std::vector<float> bins(9, 0.f);
  for (int k = 0; k < 36; ++k) bins[k % 9] += d.at<float>(k);
  return bins;
}

// `target` scaled by `factor`, centred at `centre` on a copy of `background`
// (which does not scale).
cv::Mat frame_with_target(const cv::Mat& target, const cv::Mat& background, double factor, cv::Point2d centre) {
  cv::Mat frame = background.clone();
  cv::Mat scaled;
  cv::resize(target, scaled, cv::Size(), factor, factor, cv::INTER_LINEAR);
  const cv::Rect at(int(std::lround(centre.x - scaled.cols / 2.0)), int(std::lround(centre.y - scaled.rows / 2.0)),
                    scaled.cols, scaled.rows);
  scaled.copyTo(frame(at));
  return frame;
}

cv::Mat texture(cv::Size size, int blobs, std::uint64_t seed) {
  cv::Mat m(size, CV_8UC3, cv::Scalar(90, 110, 100));
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), r(2, 9), c(0, 255);
  for (int i = 0; i < blobs; ++i)
    cv::ellipse(m, {x(rng), y(rng)}, {r(rng), r(rng)}, c(rng), 0, 360, cv::Scalar(c(rng), c(rng), c(rng)), -1);
  return m;
}

// A plain reference for area_sampled_patch: each output pixel weighs every
// pixel of the image, its edge pixels repeated beyond it, by the area its
// footprint covers of it.
cv::Mat area_sampled_reference(const cv::Mat& grey, cv::Point2d centre, cv::Size2d size, cv::Size out) {
  cv::Mat ref(out, CV_64F, cv::Scalar(0));
  const double pw = size.width / out.width, ph = size.height / out.height;
  for (int j = 0; j < out.height; ++j)
    for (int i = 0; i < out.width; ++i) {
      const double x0 = centre.x - size.width / 2 + i * pw, y0 = centre.y - size.height / 2 + j * ph;
      double total = 0;
      for (int y = int(std::floor(y0)); y < int(std::ceil(y0 + ph)); ++y)
        for (int x = int(std::floor(x0)); x < int(std::ceil(x0 + pw)); ++x) {
          const double cover_x = std::min(x + 1.0, x0 + pw) - std::max(double(x), x0);
          const double cover_y = std::min(y + 1.0, y0 + ph) - std::max(double(y), y0);
          const uchar v = grey.at<uchar>(std::clamp(y, 0, grey.rows - 1), std::clamp(x, 0, grey.cols - 1));
          if (cover_x > 0 && cover_y > 0) total += cover_x * cover_y * v;
        }
      ref.at<double>(j, i) = total / (pw * ph);
    }
  return ref;
}

}  // namespace

TEST(GradientHistograms, FlatPatchIsZeroAndSizeIsCellsTimes36) {
  const cv::Mat flat(16, 24, CV_8U, cv::Scalar(77));
  const cv::Mat d = gradient_histograms(flat, 4);
  ASSERT_EQ(d.cols, 4 * 6 * 36);
  EXPECT_EQ(cv::countNonZero(d), 0);
}

TEST(GradientHistograms, EdgesFallInTheirOrientationBins) {
  cv::Mat vertical_edge(8, 8, CV_8U, cv::Scalar(0));
  vertical_edge.colRange(2, 8).setTo(200);  // the gradient points along x: angle 0, between bins 8 and 0
  const auto across = cell_bins(gradient_histograms(vertical_edge, 4));
  EXPECT_GT(across[0], 0.f);
  EXPECT_NEAR(across[0], across[8], 1e-6);
  for (int b = 1; b < 8; ++b) EXPECT_EQ(across[b], 0.f) << b;
  const auto down = cell_bins(gradient_histograms(vertical_edge.t(), 4));  // angle pi/2: bin 4's centre
  EXPECT_GT(down[4], 0.f);
  for (int b = 0; b < 9; ++b) {
    if (b != 4) {
      EXPECT_EQ(down[b], 0.f) << b;
    }
  }
  const cv::Mat d = gradient_histograms(vertical_edge, 4);
  double lo, hi;
  cv::minMaxLoc(d, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 0.2 + 1e-6);
}

TEST(GradientHistograms, RejectsBadPatches) {
  EXPECT_THROW(gradient_histograms(cv::Mat(10, 8, CV_8U, cv::Scalar(0)), 4), Error);
  EXPECT_THROW(gradient_histograms(cv::Mat(8, 8, CV_8UC3, cv::Scalar(0)), 4), Error);
  EXPECT_THROW(gradient_histograms(cv::Mat(), 4), Error);
}

// Area sampling against the plain reference on seeded random images, at
// fractional centres and sizes that shrink, keep and enlarge the patch,
// inside the image, across its edges and wholly beyond them.
TEST(AreaSampledPatch, MatchesThePlainReference) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 60; ++trial) {
    cv::Mat grey(trial == 0 ? 1 : 37 + trial % 5, trial == 0 ? 1 : 45 + trial % 7, CV_8U);  // and one pixel
    cv::randu(grey, 0, 256);
    cv::Mat sum;
    cv::integral(grey, sum, CV_64F);
    const cv::Size out(4 + trial % 9, 3 + trial % 6);
    const cv::Size2d size(2 + 28 * unit(rng), 2 + 22 * unit(rng));  // about 0.2x to 7x the output's side
    // Centres from a patch's width beyond the left edge to beyond the right.
    const cv::Point2d centre(-size.width + unit(rng) * (grey.cols + 2 * size.width),
                             -size.height + unit(rng) * (grey.rows + 2 * size.height));
    const cv::Mat got = area_sampled_patch(sum, centre, size, out);
    const cv::Mat want = area_sampled_reference(grey, centre, size, out);
    ASSERT_EQ(got.type(), CV_8U);
    ASSERT_EQ(got.size(), out);
    for (int j = 0; j < out.height; ++j)
      for (int i = 0; i < out.width; ++i)
        ASSERT_NEAR(got.at<uchar>(j, i), want.at<double>(j, i), 0.5 + 1e-6)
            << "trial " << trial << " at " << i << "," << j;
  }
}

// A patch wholly beyond the image on one side only is the edge column
// repeated, which varies down it (the filter's integral of such levels keeps
// that column, not one pixel); the filter tracks there.
TEST(AreaSampledPatch, BeyondOneEdgeRepeatsThatEdge) {
  cv::Mat frame(120, 100, CV_8U);
  for (int y = 0; y < frame.rows; ++y) frame.row(y).setTo((y / 6) % 2 ? 200 : 30);  // horizontal stripes
  cv::Mat sum;
  cv::integral(frame, sum, CV_64F);
  const cv::Mat patch = area_sampled_patch(sum, {-40, 60}, {20, 40}, {8, 16});
  double lo, hi;
  cv::minMaxLoc(patch, &lo, &hi);
  EXPECT_LT(lo, 60.0);
  EXPECT_GT(hi, 170.0);
  ScaleFilter filter;
  filter.init(frame, Box{0, 40, 20, 40});
  EXPECT_NO_THROW(filter.track(frame, {-40, 60}, true));
}

TEST(AreaSampledPatch, RejectsBadInput) {
  cv::Mat sum;
  cv::integral(cv::Mat(10, 10, CV_8U, cv::Scalar(5)), sum, CV_64F);
  EXPECT_THROW(area_sampled_patch(cv::Mat(1, 1, CV_64F, cv::Scalar(0)), {5, 5}, {4, 4}, {4, 4}), Error);
  EXPECT_THROW(area_sampled_patch(cv::Mat(sum.size(), CV_32F), {5, 5}, {4, 4}, {4, 4}), Error);
  EXPECT_THROW(area_sampled_patch(sum, {5, 5}, {0, 4}, {4, 4}), Error);
  EXPECT_THROW(area_sampled_patch(sum, {5, 5}, {4, 4}, {0, 4}), Error);
  EXPECT_THROW(area_sampled_patch(sum, {std::nan(""), 5}, {4, 4}, {4, 4}), Error);
  EXPECT_THROW(area_sampled_patch(sum, {5, 5}, {4, INFINITY}, {4, 4}), Error);
  EXPECT_EQ(cv::countNonZero(area_sampled_patch(sum, {5, 5}, {4, 4}, {4, 4}) != 5), 0);
}

// Levels 2% apart of a 20-pixel target, and a centre moved by a third of a
// pixel, each give another patch (whole-pixel crops gave the same one).
TEST(AreaSampledPatch, SeesSubPixelChangesOfSizeAndCentre) {
  const cv::Mat frame = texture({80, 60}, 120, 33);
  cv::Mat grey, sum;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  cv::integral(grey, sum, CV_64F);
  const cv::Size out(24, 24);
  const cv::Point2d centre(40.2, 30.1);
  const cv::Mat base = area_sampled_patch(sum, centre, {20, 20}, out);
  EXPECT_GT(cv::norm(base, area_sampled_patch(sum, centre, {20.4, 20.4}, out), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(base, area_sampled_patch(sum, centre + cv::Point2d(0.33, 0), {20, 20}, out), cv::NORM_L1), 0.0);
}

// The target grows to 1.3 times its size over 40 frames and shrinks back to
// 0.85; the filter, given the true centre, follows within 4% at each turn.
TEST(ScaleFilter, FollowsASyntheticTargetsSize) {
  const cv::Mat target = texture({40, 56}, 60, 5), background = texture({320, 240}, 400, 6);
  const cv::Point2d centre(160, 120);
  ScaleFilter filter;
  filter.init(frame_with_target(target, background, 1.0, centre), box_at_centre(centre.x, centre.y, 40, 56));
  EXPECT_DOUBLE_EQ(filter.factor(), 1.0);
  double truth = 1.0;
  auto run = [&](int frames, double per_frame) {
    for (int i = 0; i < frames; ++i) {
      truth *= per_frame;
      const cv::Mat frame = frame_with_target(target, background, truth, centre);
      filter.track(frame, centre, true);
    }
  };
  run(40, std::pow(1.3, 1.0 / 40));
  EXPECT_NEAR(std::log(filter.factor()), std::log(truth), std::log(1.04));
  run(40, std::pow(0.85 / 1.3, 1.0 / 40));
  EXPECT_NEAR(std::log(filter.factor()), std::log(truth), std::log(1.04));
  EXPECT_NEAR(filter.size().width, 40 * filter.factor(), 1e-6);
  EXPECT_NEAR(filter.size().height, 56 * filter.factor(), 1e-6);
}

// A target growing slowly (0.3% a frame, a sixth of a level): whole levels
// move the size in steps of 2%, so that it only ever takes 1.02^k; the
// parabola places it between levels and follows more closely.
TEST(ScaleFilter, SubLevelFollowsASlowlyGrowingTargetBetweenLevels) {
  const cv::Mat target = texture({40, 56}, 60, 41), background = texture({320, 240}, 400, 42);
  const cv::Point2d centre(160, 120);
  auto run = [&](bool sub_level, bool& only_whole_levels) {
    ScaleFilterParams p;
    p.sub_level = sub_level;
    ScaleFilter filter(p);
    filter.init(frame_with_target(target, background, 1.0, centre), box_at_centre(centre.x, centre.y, 40, 56));
    double truth = 1.0, error = 0;
    only_whole_levels = true;
    for (int i = 0; i < 60; ++i) {
      truth *= 1.003;
      filter.track(frame_with_target(target, background, truth, centre), centre, true);
      const double levels = std::log(filter.factor()) / std::log(p.step);
      only_whole_levels = only_whole_levels && std::abs(levels - std::round(levels)) < 1e-6;
      error += std::abs(std::log(filter.factor() / truth)) / 60;
    }
    return error;
  };
  bool whole_only_plain = false, whole_only_sub = true;
  const double plain = run(false, whole_only_plain), sub = run(true, whole_only_sub);
  EXPECT_TRUE(whole_only_plain);
  EXPECT_FALSE(whole_only_sub);
  EXPECT_LT(sub, plain);
  EXPECT_LT(sub, std::log(1.02));  // within a level of the truth on average
}

// Reusing the levels a move keeps learns what describing them afresh does.
TEST(ScaleFilter, ReusedLevelsMatchFreshOnes) {
  const cv::Mat target = texture({36, 44}, 50, 9), background = texture({320, 240}, 400, 10);
  const cv::Point2d centre(150, 110);
  ScaleFilterParams reused_params, fresh_params;
  reused_params.aspect = fresh_params.aspect = true;
  reused_params.sub_level = fresh_params.sub_level = false;  // reuse is for whole-level moves
  fresh_params.reuse_levels = false;
  ScaleFilter reused(reused_params), fresh(fresh_params);
  const Box first = box_at_centre(centre.x, centre.y, 36, 44);
  reused.init(frame_with_target(target, background, 1.0, centre), first);
  fresh.init(frame_with_target(target, background, 1.0, centre), first);
  double truth = 1.0;
  for (int i = 0; i < 30; ++i) {
    truth *= i < 15 ? 1.03 : 0.97;
    const cv::Mat frame = frame_with_target(target, background, truth, centre);
    const cv::Size2d a = reused.track(frame, centre, true), b = fresh.track(frame, centre, true);
    ASSERT_DOUBLE_EQ(a.width, b.width) << "frame " << i;
    ASSERT_DOUBLE_EQ(a.height, b.height) << "frame " << i;
  }
  EXPECT_NE(reused.factor(), 1.0);
}

// The aspect filter: a target whose width grows by 1.3 and whose height
// shrinks by 1/1.1 over 40 frames; the size filter alone keeps the first
// aspect, the two follow both sides within 5%.
TEST(ScaleFilter, AspectFilterFollowsAStretchingTarget) {
  const cv::Mat target = texture({40, 56}, 60, 11), background = texture({320, 240}, 400, 12);
  const cv::Point2d centre(160, 120);
  auto stretched = [&](double fw, double fh) {
    cv::Mat t;
    cv::resize(target, t, cv::Size(), fw, fh, cv::INTER_LINEAR);
    return frame_with_target(t, background, 1.0, centre);
  };
  ScaleFilterParams with_aspect;
  with_aspect.aspect = true;
  ScaleFilter plain, both(with_aspect);
  const Box first = box_at_centre(centre.x, centre.y, 40, 56);
  plain.init(stretched(1, 1), first);
  both.init(stretched(1, 1), first);
  const int frames = 40;
  const double fw = std::pow(1.3, 1.0 / frames), fh = std::pow(1 / 1.1, 1.0 / frames);
  for (int i = 1; i <= frames; ++i) {
    const cv::Mat frame = stretched(std::pow(fw, i), std::pow(fh, i));
    plain.track(frame, centre, true);
    both.track(frame, centre, true);
  }
  const cv::Size2d want(40 * 1.3, 56 / 1.1);
  EXPECT_NEAR(both.size().width / want.width, 1.0, 0.05);
  EXPECT_NEAR(both.size().height / want.height, 1.0, 0.05);
  EXPECT_NEAR(plain.size().width / plain.size().height, 40.0 / 56.0, 1e-9);
}

// A target that keeps its size keeps the factor at 1 (on a 1-channel frame).
TEST(ScaleFilter, StillTargetStaysAtOne) {
  const cv::Mat target = texture({30, 30}, 40, 7), background = texture({200, 160}, 200, 8);
  const cv::Point2d centre(100, 80);
  cv::Mat frame = frame_with_target(target, background, 1.0, centre), grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  ScaleFilter filter;
  filter.init(grey, box_at_centre(centre.x, centre.y, 30, 30));
  for (int i = 0; i < 10; ++i) filter.track(grey, centre, true);
  EXPECT_NEAR(filter.factor(), 1.0, 1e-6);  // the parabola through a float response: within rounding
}

TEST(ScaleFilter, RejectsBadInput) {
  auto with = [](auto set) {
    ScaleFilterParams p;
    set(p);
    return p;
  };
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.scales = 4; })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.scales = 257; })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.step = 1.0; })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.step = 1.05; })}, Error);  // 1.05^32 = 4.8
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.learning_rate = 1.5; })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.lambda = 0; })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.sigma_factor = std::nan(""); })}, Error);
  EXPECT_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.max_model_area = 8; })}, Error);
  EXPECT_NO_THROW(ScaleFilter{with([](ScaleFilterParams& p) { p.scales = 17, p.step = 1.05; })});  // fDSST's
  ScaleFilter filter;
  const cv::Mat frame(100, 100, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(filter.track(frame, {50, 50}, true), Error);
  EXPECT_THROW(filter.init(frame, Box{10, 10, 0, 5}), Error);
  EXPECT_THROW(filter.init(cv::Mat(), Box{10, 10, 5, 5}), Error);
  EXPECT_THROW(filter.init(cv::Mat(100, 100, CV_32F, cv::Scalar(0)), Box{10, 10, 5, 5}), Error);
  EXPECT_THROW(filter.init(frame, Box{500, 10, 20, 20}), Error);     // centred outside the frame
  EXPECT_THROW(filter.init(frame, Box{-200, -200, 500, 500}), Error);  // sides beyond twice the frame's
  // A box at the edge, then centres beyond it, described from repeated edge
  // pixels; a featureless frame (every response 0) moves no size.
  filter.init(frame, Box{90, 90, 20, 20});
  for (const cv::Point2d centre : {cv::Point2d(200, 200), cv::Point2d(-500, 40), cv::Point2d(3e12, -4e15)}) {
    EXPECT_NO_THROW(filter.track(frame, centre, true));
    EXPECT_EQ(filter.size(), cv::Size2d(20, 20));
  }
  EXPECT_THROW(filter.track(frame, {std::nan(""), 4}, true), Error);
}

// In ILNET (IlnetParams::scale_filter): `reported` sizes the reported box
// alone, so every frame is located where it is without the filter, with the
// same centres; `tracked` sizes the tracker's own box too, which changes
// where later frames search. On a target growing 2% a frame the reported
// size follows it.
TEST(ScaleFilter, IlnetReportedSizesOnlyTheReportedBox) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const cv::Mat object = textured_object(cv::Scalar(250, 30, 30)), background = wide_background();
  const int frames = 16;
  auto truth = [&](int i) {
    const double grown = std::pow(1.02, i);
    return box_at_centre(200 + 3 * i, 150 + i, 40 * grown, 48 * grown);
  };
  std::vector<cv::Mat> video;
  for (int i = 0; i < frames; ++i) {
    const cv::Point2d centre(truth(i).center_x(), truth(i).center_y());
    video.push_back(frame_with_target(object, background, std::pow(1.02, i), centre));
  }
  auto track = [&](const std::string& use) {
    TrackerOptions o = light_ilnet_options(3);
    o.params["scale_filter"] = use;
    auto t = create_tracker("ilnet", o);
    t->init(video[0], truth(0));
    std::vector<TrackResult> out;
    for (int i = 1; i < frames; ++i) out.push_back(t->update(video[i]));
    const auto times = t->diagnostics()->stage_times();  // its time is a stage of its own, within the frames'
    EXPECT_EQ(times.count(stage::kScaleFilter), use == "off" ? 0u : 1u) << use;
    if (use != "off") {
      EXPECT_LT(times.at(stage::kScaleFilter), times.at(stage::kFrames));
    }
    return out;
  };
  const auto off = track("off"), reported = track("reported"), tracked = track("tracked");
  bool sized = false, moved = false;
  for (std::size_t i = 0; i < off.size(); ++i) {
    ASSERT_TRUE(off[i].located && reported[i].located) << "frame " << i + 2;
    EXPECT_NEAR(reported[i].box.center_x(), off[i].box.center_x(), 1e-6) << "frame " << i + 2;
    EXPECT_NEAR(reported[i].box.center_y(), off[i].box.center_y(), 1e-6) << "frame " << i + 2;
    EXPECT_EQ(reported[i].score, off[i].score) << "frame " << i + 2;
    sized = sized || std::abs(reported[i].box.area() / off[i].box.area() - 1) > 1e-3;
    moved = moved || std::abs(tracked[i].box.center_x() - off[i].box.center_x()) > 1e-3;
  }
  EXPECT_TRUE(sized) << "the filter sized no reported box";
  EXPECT_TRUE(moved) << "the tracked size changed no later search";
  const Box last = reported.back().box, want = truth(frames - 1);
  EXPECT_NEAR(std::log(last.area() / want.area()), 0.0, 2 * std::log(1.06)) << last.w << "x" << last.h;
  EXPECT_GT(iou(last, want), 0.7);
  for (const auto& [name, value] : std::map<std::string, std::string>{{"scale_filter", "sideways"},
                                                                      {"scale_filter_rate", "2"}}) {
    TrackerOptions o{3};
    o.params[name] = value;
    EXPECT_NE(error_of([&] { create_tracker("ilnet", o); }).find(name), std::string::npos) << name;
  }
}
