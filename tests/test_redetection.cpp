// Where ILNET searches while lost, and when it believes a detection again.
#include <gtest/gtest.h>

#include "track/redetection.hpp"

using namespace ilnet;
using namespace ilnet::track;

namespace {

const cv::Size kImage(640, 360);
const Box kLast{100, 100, 40, 48};
// A search of `input` pixels scores candidates within 100 px across and 80 px
// down of its centre, whatever the input (the tests only count tiles).
cv::Point2d half_cover(int) { return {100, 80}; }

}  // namespace

TEST(Redetection, TrackingSearchesAtTheLastBoxWithTheBaseInput) {
  Redetection r({});
  EXPECT_FALSE(r.lost());
  const auto s = r.next(kLast, kImage, half_cover);
  EXPECT_EQ(s.input, 299);
  EXPECT_EQ(s.centre, cv::Point2d(120, 124));
}

TEST(Redetection, LostWidensThenAlternatesTheLastPlaceWithAScanOfTheFrame) {
  Redetection r({});  // 299 + 64 a frame up to 491: three frames to the most
  std::vector<int> inputs;
  for (int i = 0; i < 3; ++i) {
    r.miss();
    const auto s = r.next(kLast, kImage, half_cover);
    inputs.push_back(s.input);
    EXPECT_EQ(s.centre, cv::Point2d(120, 124)) << "widening stays at the last place";
  }
  EXPECT_EQ(inputs, (std::vector<int>{363, 427, 491}));
  const auto tiles = Redetection::scan_tiles(kImage, half_cover(491));
  // 640 / 200 -> 4 columns, 360 / 160 -> 3 rows.
  ASSERT_EQ(tiles.size(), 12u);
  std::vector<cv::Point2d> scanned;
  for (int i = 0; i < 2 * 12; ++i) {
    r.miss();
    const auto s = r.next(kLast, kImage, half_cover);
    EXPECT_EQ(s.input, 491);
    if (i % 2 == 1) EXPECT_EQ(s.centre, cv::Point2d(120, 124)) << "every other frame: the last place";
    else scanned.push_back(s.centre);
  }
  EXPECT_EQ(scanned, tiles) << "one full scan in 24 lost frames";
  EXPECT_EQ(r.lost_frames(), 27u);
}

TEST(Redetection, ASmallerWideningStepTakesMoreFramesToTheMost) {
  RedetectionParams p;
  p.widen_step = 50;  // 299 + 50 a frame; the last step stops at 491
  Redetection r(p);
  std::vector<int> inputs;
  std::vector<cv::Point2d> centres;
  for (int i = 0; i < 6; ++i) {
    r.miss();
    const auto s = r.next(kLast, kImage, half_cover);
    inputs.push_back(s.input), centres.push_back(s.centre);
  }
  EXPECT_EQ(inputs, (std::vector<int>{349, 399, 449, 491, 491, 491}));
  // The scan's first tile the frame after the most is reached, then the last place again.
  const cv::Point2d last(120, 124);
  EXPECT_EQ(centres, (std::vector<cv::Point2d>{last, last, last, last,
                                                Redetection::scan_tiles(kImage, half_cover(491))[0], last}));
}

TEST(Redetection, TilesCoverTheWholeImage) {
  for (cv::Size image : {cv::Size(640, 360), cv::Size(101, 1000), cv::Size(1, 1)})
    for (cv::Point2d half : {cv::Point2d(100, 80), cv::Point2d(7.5, 300), cv::Point2d(1000, 1000)}) {
      const auto tiles = Redetection::scan_tiles(image, half);
      for (int y = 0; y < image.height; y += 7)
        for (int x = 0; x < image.width; x += 7) {
          bool covered = false;
          for (const auto& t : tiles) covered |= std::abs(x - t.x) <= half.x + 0.5 && std::abs(y - t.y) <= half.y + 0.5;
          ASSERT_TRUE(covered) << image << " " << half << " misses (" << x << ", " << y << ")";
        }
    }
}

TEST(Redetection, OnlyConfirmedDetectionsEndTheLoss) {
  Redetection r({});
  r.miss();
  const Box seen{400, 200, 40, 48};
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending) << "one detection is not enough";
  EXPECT_TRUE(r.lost());
  // The pending detection is searched again, at the base input.
  const auto s = r.next(kLast, kImage, half_cover);
  EXPECT_EQ(s.centre, cv::Point2d(420, 224));
  EXPECT_EQ(s.input, 299);
  // A second detection far from the first starts the count again...
  EXPECT_EQ(r.detect({100, 300, 40, 48}, kLast), Redetection::Detection::kPending);
  // ...one within a mean size (44 px) of it confirms.
  EXPECT_EQ(r.detect({130, 300, 40, 48}, kLast), Redetection::Detection::kConfirmed);
  EXPECT_FALSE(r.lost());
  EXPECT_EQ(r.lost_frames(), 0u);
  // A miss between two detections drops the pending one.
  r.miss();
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending);
  r.miss();
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending);
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kConfirmed);
}

TEST(Redetection, WithoutScanOrConfirmationItIsThePlainWidening) {
  RedetectionParams p;
  p.scan = false, p.confirm_frames = 1;
  Redetection r(p);
  for (int i = 0; i < 10; ++i) r.miss();
  const auto s = r.next(kLast, kImage, half_cover);
  EXPECT_EQ(s.input, 491);
  EXPECT_EQ(s.centre, cv::Point2d(120, 124));
  EXPECT_EQ(r.detect({400, 200, 40, 48}, kLast), Redetection::Detection::kConfirmed);
}

TEST(Redetection, ADetectionWhereTheTargetWasLastSeenEndsTheLossAtOnce) {
  RedetectionParams p;
  p.accept_near = 1.0;
  Redetection r(p);
  r.miss();
  // 50 px across from kLast's centre (40 wide): not near, so it waits.
  EXPECT_EQ(r.detect({150, 100, 40, 48}, kLast), Redetection::Detection::kPending);
  r.miss();
  // 30 px across: within one width, no confirmation needed.
  EXPECT_EQ(r.detect({130, 100, 40, 48}, kLast), Redetection::Detection::kNearLast);
  EXPECT_FALSE(r.lost());
  // Off (the default), the same detection waits.
  Redetection off({});
  off.miss();
  EXPECT_EQ(off.detect({130, 100, 40, 48}, kLast), Redetection::Detection::kPending);
}

TEST(Redetection, WithAGapAPendingDetectionOutlivesThatManyMisses) {
  RedetectionParams p;
  p.confirm_gap = 1;
  Redetection r(p);
  r.miss();
  const Box seen{400, 200, 40, 48};
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending);
  r.miss();
  // Still pending: the search stays on it, and the loss counts on.
  EXPECT_EQ(r.next(kLast, kImage, half_cover).centre, cv::Point2d(420, 224));
  EXPECT_EQ(r.lost_frames(), 3u);
  // A detection one miss later, within a mean size of it, confirms.
  EXPECT_EQ(r.detect({410, 205, 40, 48}, kLast), Redetection::Detection::kConfirmed);
  EXPECT_FALSE(r.lost());
  // Two misses in a row drop it: the next detection waits again.
  r.miss();
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending);
  r.miss();
  r.miss();
  const auto s = r.next(kLast, kImage, half_cover);
  EXPECT_NE(s.centre, cv::Point2d(420, 224)) << "no longer searched at the dropped detection";
  EXPECT_EQ(s.input, 491);
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kPending);
  EXPECT_EQ(r.detect(seen, kLast), Redetection::Detection::kConfirmed);
}
