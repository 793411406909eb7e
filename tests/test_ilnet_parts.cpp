// The ILNET tracker's parts: samplers, the sample store, drift control,
// feature interpolation, the first frame's copies and the candidate
// geometry, and the choice of the best boxes (the heads: test_heads.cpp).
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"
#include "model_util.hpp"
#include "nn/models.hpp"
#include "track/box_ops.hpp"
#include "track/drift_control.hpp"
#include "track/feature_region.hpp"
#include "track/first_frame_maps.hpp"
#include "track/localisation.hpp"
#include "track/sample_store.hpp"
#include "track/samples.hpp"
#include "nn/reference.hpp"

using namespace ilnet;
using namespace ilnet::test;
using namespace ilnet::track;

TEST(Samples, HonourIouBoundsAndAreSeeded) {
  const Box target{100, 80, 40, 60};
  for (const SamplerParams p : {SamplerParams{SampleKind::kGaussian, 0.1, 1.3}, SamplerParams{SampleKind::kUniform, 1.0, 1.6},
                                SamplerParams{SampleKind::kWhole, 0.0, 1.2}})
    for (auto [lo, hi] : {std::pair<double, double>{0.7, 1.0}, {0.0, 0.5}, {0.0, 0.3}}) {
      std::mt19937_64 rng(9);
      const auto boxes = draw_samples(target, 200, p, {320, 240}, lo, hi, rng);
      if ((p.kind == SampleKind::kGaussian) == (lo > 0)) {
        EXPECT_GT(boxes.size(), 50u);
      }
      for (const auto& b : boxes) {
        EXPECT_GE(iou(b, target), lo);
        EXPECT_LE(iou(b, target), hi);
        EXPECT_GE(b.w, 10);
      }
      std::mt19937_64 again(9);
      EXPECT_EQ(boxes, draw_samples(target, 200, p, {320, 240}, lo, hi, again));
    }
}

// Localisation classes (IV.A): each class's patches hold the target where
// the class says (a patch of class "up" lies lower than the target), overlap
// it >= 0.7 and are seeded; moving them by their class centres them on the
// target.
TEST(Localisation, PatchesHoldTheTargetWhereTheirClassSays) {
  const Box target{200, 150, 40, 80};
  for (int cls = 0; cls < kLocalisationClasses; ++cls) {
    std::mt19937_64 rng(3), again(3);
    const auto patches = localisation_patches(target, cls, 300, 0.1, 0.03, {640, 480}, rng, {});
    ASSERT_GT(patches.size(), 250u) << "class " << cls;
    EXPECT_EQ(patches, localisation_patches(target, cls, 300, 0.1, 0.03, {640, 480}, again, {}));
    // Mean centre offsets from the target in its widths / heights, before and after the move.
    double dx = 0, dy = 0, moved_dx = 0, moved_dy = 0;
    const double n = double(patches.size());
    for (const Box& p : patches) {
      EXPECT_GE(iou(p, target), 0.7);
      const Box m = move_by_class(p, cls, 0.1);
      dx += (p.center_x() - target.center_x()) / target.w / n, dy += (p.center_y() - target.center_y()) / target.h / n;
      moved_dx += (m.center_x() - target.center_x()) / target.w / n;
      moved_dy += (m.center_y() - target.center_y()) / target.h / n;
    }
    const double ex = cls == kLeft ? 0.1 : cls == kRight ? -0.1 : 0.0;  // a "left" patch lies right of the target
    const double ey = cls == kUp ? 0.1 : cls == kDown ? -0.1 : 0.0;
    // The IoU >= 0.7 filter trims the far tail: a bias toward the target of
    // ~0.01, and the means' standard errors are ~0.003.
    EXPECT_NEAR(dx, ex, 0.025) << "class " << cls;
    EXPECT_NEAR(dy, ey, 0.025) << "class " << cls;
    EXPECT_NEAR(moved_dx, 0.0, 0.025) << "class " << cls;
    EXPECT_NEAR(moved_dy, 0.0, 0.025) << "class " << cls;
  }
  std::mt19937_64 rng(3);
  const auto inside = localisation_patches(target, kUp, 60, 0.1, 0.03, {640, 480}, rng,
                                           [&](const Box& b) { return b.center_y() < target.center_y() + 8; });
  ASSERT_FALSE(inside.empty());
  for (const Box& p : inside) EXPECT_LT(p.center_y(), target.center_y() + 8);
  EXPECT_THROW(move_by_class(target, kLocalisationClasses, 0.1), Error);
  EXPECT_THROW(localisation_patches(target, -1, 5, 0.1, 0.03, {640, 480}, rng, {}), Error);
}

// Drift control: a jump beyond max_jump is judged from the trusted box and
// held for `hold` frames unless back near it; a re-detection's box stays
// "held after loss" until a box is trusted.
TEST(DriftControl, HoldsJumpsFromTheTrustedBoxAndAcceptsAfterHoldFrames) {
  const Box start{100, 100, 20, 40};
  auto at = [&](double dx, double dy) { return Box{start.x + dx, start.y + dy, start.w, start.h}; };
  DriftControl d(1.0, 2);
  d.reset(start);
  EXPECT_TRUE(d.trusts(at(15, 0), start)) << "0.75 widths";
  EXPECT_EQ(d.trusted_box(), at(15, 0));
  EXPECT_FALSE(d.trusts(at(40, 0), at(15, 0))) << "1.25 widths from the trusted box";
  EXPECT_FALSE(d.trusts(at(42, 0), at(40, 0))) << "judged from the trusted box, not the last";
  EXPECT_TRUE(d.trusts(at(44, 0), at(42, 0))) << "after 2 held frames the new place is accepted";
  EXPECT_EQ(d.trusted_box(), at(44, 0));
  EXPECT_FALSE(d.trusts(at(44, 60), at(44, 0))) << "1.5 heights down";
  EXPECT_TRUE(d.trusts(at(50, 10), at(44, 60))) << "back near the trusted box";
  d.reacquired();
  EXPECT_TRUE(d.held_after_loss());
  EXPECT_FALSE(d.trusts(at(90, 10), at(50, 10)));
  EXPECT_TRUE(d.held_after_loss()) << "still held on the re-detection's box";
  EXPECT_TRUE(d.trusts(at(52, 10), at(90, 10)));
  EXPECT_FALSE(d.held_after_loss());
  DriftControl last_only(1.0, 0);  // hold 0: each frame judged from the previous one
  last_only.reset(start);
  EXPECT_FALSE(last_only.trusts(at(40, 0), start));
  EXPECT_TRUE(last_only.trusts(at(42, 0), at(40, 0)));
  DriftControl any(0.0, 20);  // max_jump 0: every frame trusted
  any.reset(start);
  any.reacquired();
  EXPECT_TRUE(any.trusts(at(400, 0), start));
  EXPECT_FALSE(any.held_after_loss());
  EXPECT_EQ(any.trusted_box(), at(400, 0)) << "every trusted box is the trusted place";
}

// A memory keeping part of a set ordered by class keeps every class.
TEST(Samples, AppendSpreadKeepsEveryClassOfAnOrderedSet) {
  Samples ordered(2);
  for (int cls = 0; cls < 5; ++cls)
    for (int k = 0; k < 100; ++k) {
      float* r = ordered.grow(1);
      r[0] = float(cls), r[1] = float(k);
      ordered.labels.push_back(cls);
    }
  Samples kept(2);
  kept.append_spread(ordered, 50);
  ASSERT_EQ(kept.count(), 50u);
  ASSERT_EQ(kept.labels.size(), 50u);
  for (int cls = 0; cls < 5; ++cls) EXPECT_EQ(std::count(kept.labels.begin(), kept.labels.end(), cls), 10);
  for (std::size_t i = 0; i < kept.count(); ++i) {
    EXPECT_EQ(kept.row(i)[0], float(kept.labels[i])) << "rows travel with their labels";
    EXPECT_EQ(kept.row(i)[1], float((i % 10) * 10));
  }
  Samples all(2);
  all.append_spread(ordered, 1000);  // more than there are: every row once, in order
  EXPECT_EQ(all.rows, ordered.rows);
  EXPECT_EQ(all.labels, ordered.labels);
  Samples none(2);
  none.append_spread(ordered, 0);
  EXPECT_EQ(none.count(), 0u);
}

// py-MDNet's aspect: width and height each vary by up to the factor, on their own.
TEST(Samples, AspectVariesWidthAndHeightApart) {
  const Box target{100, 80, 40, 60};
  std::mt19937_64 rng(3);
  const auto kept = draw_samples(target, 300, SamplerParams{SampleKind::kUniform, 0.3, 0.0}, {320, 240}, 0, 1, rng);
  for (const auto& b : kept) EXPECT_DOUBLE_EQ(b.w / b.h, 40.0 / 60.0);
  const auto varied = draw_samples(target, 300, SamplerParams{SampleKind::kUniform, 0.3, 0.0, 1.1}, {320, 240}, 0, 1, rng);
  double lo = 10, hi = 0;
  for (const auto& b : varied) {
    EXPECT_GE(b.w, 40 / 1.1 - 1e-9);
    EXPECT_LE(b.w, 40 * 1.1 + 1e-9);
    EXPECT_GE(b.h, 60 / 1.1 - 1e-9);
    EXPECT_LE(b.h, 60 * 1.1 + 1e-9);
    lo = std::min(lo, (b.w / b.h) / (40.0 / 60.0)), hi = std::max(hi, (b.w / b.h) / (40.0 / 60.0));
  }
  EXPECT_LT(lo, 1 / 1.1) << "aspects span about 1.1^-2 .. 1.1^2";
  EXPECT_GT(hi, 1.1);
}

namespace {

struct VggmRegions {
  std::unique_ptr<nn::GraphBackbone> net = nn::make_vggm(nn::random_vggm_weights(21), "random")->new_graph_backbone();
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

// A box of another aspect than the map's reads its nine cells ax and ay cells
// apart (ax * ay = 1), each by bilinear interpolation: checked against a plain
// reference on a seeded random map, and the map's own aspect is the usual read.
TEST(Interpolation, OtherAspectsReadCellsFurtherApart) {
  Region region;
  region.map.height = 9, region.map.width = 11, region.map.channels = 3;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 9 * 11 * 3; ++i) region.map.data.push_back(u(rng));
  region.center = {100, 80}, region.sx = 75.0 / 40, region.sy = 75.0 / 30, region.input = {176, 144};
  region.first = {8, 8}, region.jump = 16;
  ScaleSpace space(40, 30);
  space.add(region);
  auto bilinear = [&](double x, double y, int k) {  // plain reference, x = column, y = row
    const int c = std::min(int(x), 9), r = std::min(int(y), 7);
    const double tx = x - c, ty = y - r;
    auto at = [&](int rr, int cc) { return double(region.map.cell(rr, cc)[k]); };
    return (1 - tx) * (1 - ty) * at(r, c) + tx * (1 - ty) * at(r, c + 1) + (1 - tx) * ty * at(r + 1, c) +
           tx * ty * at(r + 1, c + 1);
  };
  const cv::Point2d c0 = region.cell_of(100, 80);
  for (double aspect : {1.0, 1.1, 1 / 1.1, 1.3}) {
    for (auto [dx, dy] : {std::pair{0.0, 0.0}, {0.37, -0.81}, {-1.2, 1.5}}) {
      const cv::Point2d at = region.image_of(c0.x + dx, c0.y + dy);
      const Box b = box_at_centre(at.x, at.y, 40 * aspect, 30 / aspect);
      const auto [ax, ay] = space.aspect_of(b);
      EXPECT_NEAR(ax, aspect, 1e-9);
      EXPECT_NEAR(ay, 1 / aspect, 1e-9);
      ASSERT_TRUE(space.covers(b));
      std::vector<float> got(space.feature_size());
      space.feature(b, got.data());
      const cv::Point2d cell = region.cell_of(at.x, at.y);
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
          for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(got[((i + 1) * 3 + j + 1) * 3 + k], bilinear(cell.x + j * ax, cell.y + i * ay, k), 1e-5)
                << "aspect " << aspect << " cell " << i << "," << j;
    }
  }
  // The grid of a wider box reaches further across: near the edge it is not covered.
  const cv::Point2d edge = region.image_of(1.05, c0.y);
  EXPECT_TRUE(space.covers(box_at_centre(edge.x, edge.y, 40, 30)));
  EXPECT_FALSE(space.covers(box_at_centre(edge.x, edge.y, 40 * 1.2, 30 / 1.2)));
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

// The engine keeps a reference to its backbone's graph: a copied or moved
// backbone would leave it dangling, so neither is allowed.
static_assert(!std::is_copy_constructible_v<nn::GraphBackbone> && !std::is_move_constructible_v<nn::GraphBackbone> &&
                  !std::is_move_assignable_v<nn::GraphBackbone>,
              "GraphBackbone must stay where it was built");

// IlnetParams::init_context_copies: the target box is the frame's own, the
// surroundings beyond two margins the frame moved by a search region.
TEST(FirstFrameCopies, ContextSwappedKeepsTheTargetAndMovesTheRest) {
  cv::Mat frame(240, 320, CV_8UC3);
  cv::randu(frame, 0, 256);
  const Box target{140, 100, 20, 30};  // a search region: 80 x 120 pixels
  IlnetParams p;
  for (int copy = 0; copy < 4; ++copy) {
    const cv::Mat out = context_swapped_frame(frame, target, copy, p);
    ASSERT_EQ(out.size(), frame.size());
    ASSERT_EQ(out.type(), frame.type());
    // The target box itself.
    EXPECT_EQ(cv::norm(out(cv::Rect(140, 100, 20, 30)), frame(cv::Rect(140, 100, 20, 30)), cv::NORM_INF), 0.0)
        << "copy " << copy;
    // Beyond two margins (10 x 15 pixels): the pixel one search region away
    // (right, left, down, up), away from the borders' mirror.
    const int dx[4] = {80, -80, 0, 0}, dy[4] = {0, 0, 120, -120};
    const cv::Point at[4] = {{150, 30}, {150, 30}, {40, 180}, {40, 60}};
    const cv::Point from(at[copy].x - dx[copy], at[copy].y - dy[copy]);
    ASSERT_TRUE(cv::Rect(0, 0, 320, 240).contains(from));
    EXPECT_EQ(out.at<cv::Vec3b>(at[copy]), frame.at<cv::Vec3b>(from)) << "copy " << copy;
  }
  // Copy 0 just beyond two margins of the box's right edge (160 + 10): moved.
  const cv::Mat out = context_swapped_frame(frame, target, 0, p);
  EXPECT_EQ(out.at<cv::Vec3b>(115, 171), frame.at<cv::Vec3b>(115, 91));
  // A box touching the frame's corner is kept whole too.
  const Box corner{0, 0, 20, 30};
  const cv::Mat at_corner = context_swapped_frame(frame, corner, 1, p);
  EXPECT_EQ(cv::norm(at_corner(cv::Rect(0, 0, 20, 30)), frame(cv::Rect(0, 0, 20, 30)), cv::NORM_INF), 0.0);
  p.init_context_margin = 0.0;  // no margin: the box still kept
  const cv::Mat bare = context_swapped_frame(frame, target, 0, p);
  EXPECT_EQ(cv::norm(bare(cv::Rect(141, 101, 18, 28)), frame(cv::Rect(141, 101, 18, 28)), cv::NORM_INF), 0.0);
}

// IlnetParams::init_rotation_copies, init_mirror_copies: the frame turned
// about the target's centre (counter-clockwise as shown), then mirrored
// about it. Quarter turns and the mirror map pixels to pixels exactly.
TEST(FirstFrameCopies, TurnedAndMirroredAboutTheTargetsCentre) {
  cv::Mat frame(240, 320, CV_8UC3);
  cv::randu(frame, 0, 256);
  const Box target{140, 100, 20, 30};  // columns 140..159, rows 100..129: centre (149.5, 114.5)
  const cv::Mat same = turned_frame(frame, target, 0.0, false);
  ASSERT_EQ(same.size(), frame.size());
  ASSERT_EQ(same.type(), frame.type());
  EXPECT_EQ(cv::norm(same, frame, cv::NORM_INF), 0.0);
  const cv::Mat mirrored = turned_frame(frame, target, 0.0, true);  // x -> 299 - x: the box onto itself
  EXPECT_EQ(mirrored.at<cv::Vec3b>(115, 149), frame.at<cv::Vec3b>(115, 150));
  EXPECT_EQ(mirrored.at<cv::Vec3b>(20, 159), frame.at<cv::Vec3b>(20, 140));
  EXPECT_EQ(mirrored.at<cv::Vec3b>(200, 9), frame.at<cv::Vec3b>(200, 290));
  const cv::Mat turned = turned_frame(frame, target, 90.0, false);
  EXPECT_EQ(turned.at<cv::Vec3b>(104, 150), frame.at<cv::Vec3b>(115, 160));  // right of the centre -> above it
  EXPECT_EQ(turned.at<cv::Vec3b>(114, 170), frame.at<cv::Vec3b>(135, 150));  // below -> right
  EXPECT_EQ(turned.at<cv::Vec3b>(115, 0), frame.at<cv::Vec3b>(35, 149));     // from row -35: mirrored at the border
  const cv::Mat both = turned_frame(frame, target, 90.0, true);
  EXPECT_EQ(both.at<cv::Vec3b>(114, 129), frame.at<cv::Vec3b>(135, 150));  // below -> right -> left
  EXPECT_GT(cv::norm(turned_frame(frame, target, 10.0, false), frame, cv::NORM_L1), 0.0);
}

// The copies in their order (alignments, blurred, other surroundings,
// turned, mirrored), and the box regressor's phases without the turned
// ones, whose target no longer fits the box.
TEST(FirstFrameCopies, CopiesInOrderAndTheTurnedOnesMarked) {
  VggmRegions v;
  IlnetParams p;
  p.init_phases = 2, p.init_blur_copies = 1, p.init_context_copies = 1;
  p.init_rotation_copies = 2, p.init_mirror_copies = 1;
  p.init_scales = {1.0};
  const FirstFrameMaps maps = forward_first_frame_maps(*v.net, v.frame, Box{130, 90, 50, 60}, p);
  ASSERT_EQ(maps.near.size(), 7u);
  ASSERT_EQ(maps.wide.size(), 7u);
  EXPECT_EQ(maps.turned, (std::vector<bool>{false, false, false, false, true, true, false}));
  const Phases nears = maps.nears(), kept = maps.unturned(nears);
  EXPECT_EQ(kept, (Phases{nears[0], nears[1], nears[2], nears[3], nears[6]}));
  p.init_rotation_copies = 0, p.init_mirror_copies = 0;
  const FirstFrameMaps plain = forward_first_frame_maps(*v.net, v.frame, Box{130, 90, 50, 60}, p);
  EXPECT_EQ(plain.near.size(), 4u);
  EXPECT_EQ(plain.unturned(plain.nears()), plain.nears());
}

// The fine step's (and MDNet_N's) box: the mean of the k best by margin,
// against a plain full sort, on seeded random margins with ties.
TEST(BoxOps, MeanOfBestMatchesAFullSort) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> level(0, 9);  // few levels: ties happen
  for (std::size_t n : {1u, 2u, 5u, 100u})
    for (std::size_t k : {1u, 3u, 5u, 200u}) {
      std::vector<float> margin(n);
      std::vector<ilnet::Box> boxes(n);
      for (std::size_t i = 0; i < n; ++i)  // a box's size tells its margin's level
        margin[i] = float(level(rng)), boxes[i] = {double(level(rng)), 0.0, 1.0 + margin[i], 1.0};
      std::vector<float> sorted = margin;
      std::sort(sorted.begin(), sorted.end(), std::greater<float>());
      const std::size_t used = std::min(n, k);
      double sum_w = 0, sum_margin = 0;
      for (std::size_t r = 0; r < used; ++r) sum_w += 1.0 + sorted[r], sum_margin += sorted[r];
      const auto [mean, m] = ilnet::track::mean_of_best(boxes, margin, k);
      EXPECT_NEAR(mean.w, sum_w / used, 1e-12) << "n " << n << " k " << k;
      EXPECT_NEAR(m, sum_margin / used, 1e-6) << "n " << n << " k " << k;
    }
}
