// The DSST scale filter (src/track/scale_filter.hpp): its gradient
// histograms on patches whose gradients are known, and the filter on
// synthetic sequences whose target grows and shrinks by known factors.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "ilnet/error.hpp"
#include "track/scale_filter.hpp"

using namespace ilnet;
using namespace ilnet::track;

namespace {

// Bins of cell (0, 0) summed over its four normalisations.
std::vector<float> cell_bins(const cv::Mat& d) {
  std::vector<float> bins(9, 0.f);
  for (int k = 0; k < 36; ++k) bins[k % 9] += d.at<float>(k);
  return bins;
}

// A textured target (seeded random ellipses) of size `base` times `factor`
// centred in a 320x240 frame on a textured background that does not scale.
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
  const Box b = filter.box_at(centre);
  EXPECT_NEAR(b.w, 40 * filter.factor(), 1e-9);
  EXPECT_NEAR(b.center_y(), centre.y, 1e-9);
}

// A target that keeps its size keeps the factor at 1, the same on a grey frame.
TEST(ScaleFilter, StillTargetStaysAtOne) {
  const cv::Mat target = texture({30, 30}, 40, 7), background = texture({200, 160}, 200, 8);
  const cv::Point2d centre(100, 80);
  cv::Mat frame = frame_with_target(target, background, 1.0, centre), grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  ScaleFilter filter;
  filter.init(grey, box_at_centre(centre.x, centre.y, 30, 30));
  for (int i = 0; i < 10; ++i) filter.track(grey, centre, true);
  EXPECT_DOUBLE_EQ(filter.factor(), 1.0);
}

TEST(ScaleFilter, RejectsBadInput) {
  EXPECT_THROW(ScaleFilter(ScaleFilterParams{.scales = 4}), Error);
  ScaleFilter filter;
  const cv::Mat frame(100, 100, CV_8UC3, cv::Scalar(0));
  EXPECT_THROW(filter.track(frame, {50, 50}, true), Error);
  EXPECT_THROW(filter.init(frame, Box{10, 10, 0, 5}), Error);
  EXPECT_THROW(filter.init(cv::Mat(), Box{10, 10, 5, 5}), Error);
  EXPECT_THROW(filter.init(cv::Mat(100, 100, CV_32F, cv::Scalar(0)), Box{10, 10, 5, 5}), Error);
  // A box near the edge or beyond it is described from repeated edge pixels.
  filter.init(frame, Box{90, 90, 20, 20});
  EXPECT_NO_THROW(filter.track(frame, {200, 200}, true));
  EXPECT_NO_THROW(filter.track(frame, {-500, 40}, true));
}
