// The ILNET tracker's parts: heads (gradients, training), samplers, feature
// interpolation and the candidate geometry.
#include <random>

#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"
#include "model_util.hpp"
#include "nn/models.hpp"
#include "track/feature_region.hpp"
#include "track/heads.hpp"
#include "track/samples.hpp"

using namespace ilnet;
using namespace ilnet::test;
using namespace ilnet::track;

TEST(Heads, GradientsMatchFiniteDifferences) {
  const int in = 12, n = 5;
  for (int classes : {2, 5}) {
    Mlp mlp(in, classes, 7, 8);
    std::mt19937 rng(3);
    std::normal_distribution<float> d(0.f, 1.f);
    std::vector<float> x(n * in);
    for (float& v : x) v = d(rng);
    std::vector<int> labels(n);
    for (int i = 0; i < n; ++i) labels[i] = i % classes;
    std::vector<std::vector<float>> grads;
    mlp.loss_and_gradient(x.data(), labels.data(), n, grads);
    auto params = mlp.parameters();
    ASSERT_EQ(params.size(), grads.size());
    std::vector<std::vector<float>> unused;
    for (std::size_t p = 0; p < params.size(); ++p)
      for (std::size_t i = 0; i < params[p]->size(); i += std::max<std::size_t>(1, params[p]->size() / 7)) {
        float& w = (*params[p])[i];
        const float saved = w, h = 1e-2f;
        w = saved + h;
        const double up = mlp.loss_and_gradient(x.data(), labels.data(), n, unused);
        w = saved - h;
        const double down = mlp.loss_and_gradient(x.data(), labels.data(), n, unused);
        w = saved;
        const double numeric = (up - down) / (2 * h);
        EXPECT_NEAR(grads[p][i], numeric, 2e-3 + 2e-2 * std::abs(numeric)) << "param " << p << " index " << i;
      }
  }
}

// Training lowers the loss and separates two classes.
TEST(Heads, TrainingSeparatesObjectFromBackground) {
  const int in = 40, n = 128;
  std::mt19937 rng(5);
  std::normal_distribution<float> d(0.f, 1.f);
  std::vector<float> x(n * in);
  std::vector<int> labels(n);
  for (int i = 0; i < n; ++i) {
    labels[i] = i % 2;
    for (int k = 0; k < in; ++k) x[i * in + k] = d(rng) + (labels[i] ? 1.f : -1.f) * (k < 8);
  }
  Mlp mlp(in, 2, 11, 64);
  std::vector<std::vector<float>> g;
  const float before = mlp.loss_and_gradient(x.data(), labels.data(), n, g);
  for (int it = 0; it < 60; ++it) mlp.train_step(x.data(), labels.data(), n, SgdParams{5e-4f});
  const float after = mlp.loss_and_gradient(x.data(), labels.data(), n, g);
  EXPECT_LT(after, 0.5f * before);
  const auto p = mlp.probability(x.data(), n, 1);
  int correct = 0;
  for (int i = 0; i < n; ++i) correct += (p[i] > 0.5f) == (labels[i] == 1);
  EXPECT_GT(correct, n * 9 / 10);
}

TEST(Samples, HonourIouBoundsAndAreSeeded) {
  const Box target{100, 80, 40, 60};
  for (const SamplerParams p : {SamplerParams{SampleKind::kGaussian, 0.1, 1.3}, SamplerParams{SampleKind::kUniform, 1.0, 1.6},
                                SamplerParams{SampleKind::kWhole, 0.0, 1.2}})
    for (auto [lo, hi] : {std::pair<double, double>{0.7, 1.0}, {0.0, 0.5}, {0.0, 0.3}}) {
      std::mt19937_64 rng(9);
      const auto boxes = draw_samples(target, 200, p, {320, 240}, lo, hi, rng);
      if ((p.kind == SampleKind::kGaussian) == (lo > 0)) EXPECT_GT(boxes.size(), 50u);
      for (const auto& b : boxes) {
        EXPECT_GE(iou(b, target), lo);
        EXPECT_LE(iou(b, target), hi);
        EXPECT_GE(b.w, 10);
      }
      std::mt19937_64 again(9);
      EXPECT_EQ(boxes, draw_samples(target, 200, p, {320, 240}, lo, hi, again));
    }
}

namespace {

struct VggmRegions {
  std::unique_ptr<nn::GraphBackbone> net = nn::make_vggm(nn::random_vggm_weights(21), "random");
  cv::Mat frame;
  VggmRegions() {
    frame = cv::Mat(240, 320, CV_8UC3);
    cv::randu(frame, 0, 255);
    cv::GaussianBlur(frame, frame, {5, 5}, 1.0);
  }
};

double max_relative(const std::vector<float>& a, const std::vector<float>& b) {
  double err = 0, scale = 1e-9;
  for (std::size_t i = 0; i < a.size(); ++i) {
    err = std::max(err, double(std::abs(a[i] - b[i])));
    scale = std::max(scale, double(std::abs(b[i])));
  }
  return err / scale;
}

}  // namespace

// III.A: for whole-cell shifts, the interpolated feature is exactly the
// patch's own forwarded conv3 (VGG-M: valid geometry).
TEST(Interpolation, EqualsForwardingForWholeCellShifts) {
  VggmRegions v;
  const Box target{130, 90, 50, 60};
  const cv::Point2d c(target.center_x(), target.center_y());
  const Region region = forward_regions(*v.net, v.frame, c, target.w, target.h, {1.0}, {299, 299})[0];
  const int dim = 9 * 512;
  for (auto [dx, dy] : {std::pair<int, int>{0, 0}, {1, 0}, {-2, 3}, {6, -6}}) {
    const cv::Point2d at = region.image_of(region.cell_of(c.x, c.y).x + dx, region.cell_of(c.x, c.y).y + dy);
    ASSERT_TRUE(region.covers(at.x, at.y));
    std::vector<float> interpolated(dim), forwarded(dim);
    region.patch_feature(at.x, at.y, interpolated.data());
    // The same patch cropped to 107x107 on its own.
    const Region patch = forward_regions(*v.net, v.frame, at, target.w, target.h, {1.0}, {kPatchInput, kPatchInput})[0];
    ASSERT_EQ(patch.map.width, 3);
    patch.patch_feature(at.x, at.y, forwarded.data());
    // Resampling the crop separately differs only by interpolation of pixels
    // (the grid is aligned to whole network pixels for whole-cell shifts).
    EXPECT_LT(max_relative(interpolated, forwarded), 1e-3) << dx << "," << dy;
  }
}

// Between cells the feature moves continuously from one cell's to the next.
TEST(Interpolation, ContinuousBetweenCellsAndAcrossScales) {
  VggmRegions v;
  const Box target{130, 90, 50, 60};
  const cv::Point2d c(target.center_x(), target.center_y());
  ScaleSpace space(target.w, target.h);
  for (auto& r : forward_regions(*v.net, v.frame, c, target.w, target.h, {1.0 / 1.2, 1.0, 1.2}, {139, 139}))
    space.add(std::move(r));
  const Region& unit = space.regions()[1];
  const double step = unit.jump / unit.sx;  // image pixels per cell
  const int dim = space.feature_size();
  std::vector<float> a(dim), b(dim), m(dim);
  space.feature(box_at_centre(c.x, c.y, target.w, target.h), a.data());
  space.feature(box_at_centre(c.x + step, c.y, target.w, target.h), b.data());
  space.feature(box_at_centre(c.x + step / 2, c.y, target.w, target.h), m.data());
  for (int k = 0; k < dim; ++k) EXPECT_NEAR(m[k], (a[k] + b[k]) / 2, 1e-4 * (1 + std::abs(a[k])));
  // Scale 1.2 is the 1.2 map itself; 1.1 lies between 1 and 1.2.
  std::vector<float> s12(dim), s11(dim), direct(dim);
  space.feature(box_at_centre(c.x, c.y, target.w * 1.2, target.h * 1.2), s12.data());
  space.regions()[2].patch_feature(c.x, c.y, direct.data());
  EXPECT_EQ(s12, direct);
  space.feature(box_at_centre(c.x, c.y, target.w * std::sqrt(1.2), target.h * std::sqrt(1.2)), s11.data());
  for (int k = 0; k < dim; ++k) EXPECT_NEAR(s11[k], (a[k] + s12[k]) / 2, 1e-4 * (1 + std::abs(a[k])));
  EXPECT_FALSE(space.covers(box_at_centre(c.x, c.y, target.w * 1.3, target.h * 1.3)));
  EXPECT_FALSE(space.covers(box_at_centre(c.x + 3 * step, c.y, target.w, target.h)));  // 5x5 map: +-1 cell
}

// IV.C: 13 x 13 candidates k * (16/75) * (w, h) apart, k = -6..6, on the 299 map.
TEST(Candidates, GridGeometry) {
  VggmRegions v;
  const Box target{130, 90, 50, 60};
  const cv::Point2d c(target.center_x(), target.center_y());
  const Region region = forward_regions(*v.net, v.frame, c, target.w, target.h, {1.0}, {299, 299})[0];
  EXPECT_EQ(region.map.width, 15);
  const cv::Point2d c0 = region.cell_of(c.x, c.y);
  EXPECT_NEAR(c0.x, 7.0, 1e-9);  // the region's centre is the middle cell
  for (int k : {-6, -1, 1, 6}) {
    const cv::Point2d at = region.image_of(c0.x + k, c0.y + k);
    EXPECT_NEAR(at.x - c.x, k * 16.0 / 75.0 * target.w, 1e-9);
    EXPECT_NEAR(at.y - c.y, k * 16.0 / 75.0 * target.h, 1e-9);
    EXPECT_TRUE(region.covers(at.x, at.y));
  }
  EXPECT_FALSE(region.covers(region.image_of(c0.x + 7, c0.y).x, c.y));
}
