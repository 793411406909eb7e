// ILNET and MDNet_N end to end: seeds, a shared model in two threads,
// re-initialisation, the lost flag, boxes inside the image, parameter
// checks, and a regression run on a real OTB sequence (ILNET's re-detection,
// drift control and options: test_ilnet_behaviour.cpp).
#include <cmath>
#include <thread>

#include "cnn_scenes.hpp"
#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/otb_eval.hpp"
#include "ilnet/tracker.hpp"
#include "model_util.hpp"
#include "track/cnn_trackers.hpp"

using namespace ilnet;
using namespace ilnet::test;

// TrackerDiagnostics::size_profile (how the object head ranks sizes, issue
// #9): nothing before init(); then 13 sizes 1.05^-6..1.05^6 of the box given
// with finite margins, the object above the background; and asking for it
// each frame leaves the tracker's boxes and scores as they were.
TEST(CnnTrackers, SizeProfileScoresSizesAndLeavesTheTrack) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  auto make = [&](const std::string& name) {
    return name == "mdnet" ? create_mdnet(light_mdnet_params(), 4) : create_tracker(name, light_ilnet_options(4));
  };
  const Box background{170, 110, 40, 48};  // a corner the object never reaches
  for (const std::string name : {"ilnet", "mdnet"}) {
    const int frames = name == "mdnet" ? 3 : 6;
    auto plain = make(name);
    const auto expected = run(*plain, scene, frames);
    auto profiled = make(name);
    EXPECT_TRUE(profiled->diagnostics()->size_profile(scene.frame(0), scene.box(0)).empty()) << name << ": before init";
    profiled->init(scene.frame(0), scene.box(0));
    EXPECT_TRUE(profiled->diagnostics()->size_profile(scene.frame(0), Box{10, 10, 0, 5}).empty()) << name;
    for (int i = 1; i < frames; ++i) {
      const TrackResult r = profiled->update(scene.frame(i));
      EXPECT_EQ(r.box, expected[i - 1].box) << name << " frame " << i + 1;
      EXPECT_EQ(r.score, expected[i - 1].score) << name << " frame " << i + 1;
      const auto at_object = profiled->diagnostics()->size_profile(scene.frame(i), scene.box(i));
      const auto at_background = profiled->diagnostics()->size_profile(scene.frame(i), background);
      ASSERT_EQ(at_object.size(), 13u) << name;
      ASSERT_EQ(at_background.size(), 13u) << name;
      for (int k = -6; k <= 6; ++k) {
        EXPECT_NEAR(at_object[k + 6].factor, std::pow(1.05, k), 1e-12);
        EXPECT_TRUE(std::isfinite(at_object[k + 6].margin)) << name << " k " << k;
      }
      // The true size scores as the object; the background's best size does not.
      EXPECT_GT(at_object[6].margin, 0) << name << " frame " << i + 1;
      double background_best = -1e30;
      for (const SizeScore& s : at_background) background_best = std::max(background_best, s.margin);
      EXPECT_LT(background_best, at_object[6].margin) << name << " frame " << i + 1;
    }
  }
}

// Built with a thread count (the wrapper that runs each call, and the size
// profile, in its own team), the tracker's diagnostics are forwarded: the
// stage times, and the size profile the same as without the wrapper.
TEST(CnnTrackers, SizeProfileThroughTheThreadCountWrapper) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  TrackerOptions wrapped = light_ilnet_options(4);
  wrapped.threads = 1;
  auto a = create_tracker("ilnet", light_ilnet_options(4));
  auto b = create_tracker("ilnet", wrapped);
  for (auto* t : {a.get(), b.get()}) t->init(scene.frame(0), scene.box(0));
  ASSERT_NE(b->diagnostics(), nullptr);
  const auto pa = a->diagnostics()->size_profile(scene.frame(1), scene.box(1));
  const auto pb = b->diagnostics()->size_profile(scene.frame(1), scene.box(1));
  ASSERT_EQ(pb.size(), 13u);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(pa[i].margin, pb[i].margin, 1e-3 * (1 + std::abs(pa[i].margin)));
  EXPECT_FALSE(b->diagnostics()->stage_times().empty());
  EXPECT_TRUE(b->diagnostics()->has_size_profile());
  auto csrt = create_tracker("csrt");
  EXPECT_TRUE(!csrt->diagnostics() || !csrt->diagnostics()->has_size_profile());
}

// Both CNN trackers with light parameters: a seed fixes the boxes, another
// seed changes them. At ILNET's defaults, IlnetFollowsASyntheticTarget-
// AndReinitialises and Threads.IlnetGivesTheSameResultsWithOneTwoAndThree-
// Threads check that the same seed gives the same boxes.
TEST(CnnTrackers, SameSeedSameBoxesAndScoresInRange) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  const MdnetParams light = light_mdnet_params();
  auto make = [&](const std::string& name, std::uint64_t seed) {
    return name == "mdnet" ? create_mdnet(light, seed) : create_tracker(name, light_ilnet_options(seed));
  };
  for (const std::string name : {"ilnet", "mdnet"}) {
    auto a = make(name, 5);
    auto b = make(name, 5);
    const int frames = name == "mdnet" ? 3 : 8;
    const auto ra = run(*a, scene, frames), rb = run(*b, scene, frames);
    ASSERT_EQ(ra.size(), rb.size());
    for (std::size_t i = 0; i < ra.size(); ++i) {
      EXPECT_EQ(ra[i].box, rb[i].box) << name << " frame " << i + 2;
      ASSERT_TRUE(ra[i].score.has_value());
      EXPECT_GE(*ra[i].score, 0.0);
      EXPECT_LE(*ra[i].score, 1.0);
      EXPECT_TRUE(ra[i].box.valid());
    }
    auto c = make(name, 6);
    const auto rc = run(*c, scene, frames);
    bool differs = false;
    for (std::size_t i = 0; i < rc.size(); ++i) differs |= !(rc[i].box == ra[i].box);
    EXPECT_TRUE(differs) << name << ": another seed, the same boxes";
  }
}

// One immutable model shared by two trackers running in two threads: each
// gives the boxes it gives alone (per-call state is per tracker).
TEST(CnnTrackers, TwoTrackersSharingOneModelInTwoThreadsTrackAsAlone) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  const auto model = load_model("mobilenetv3");
  auto alone = create_ilnet({}, 2, nullptr, 1);
  const auto want = run(*alone, scene, 8);
  std::vector<TrackResult> got[2];
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&, k] {
      auto t = create_ilnet({}, 2, model, 1);
      got[k] = run(*t, scene, 8);
    });
  for (auto& t : threads) t.join();
  for (const auto& g : got) {
    ASSERT_EQ(g.size(), want.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      EXPECT_EQ(g[i].box, want[i].box) << "frame " << i + 2;
      EXPECT_EQ(g[i].score, want[i].score) << "frame " << i + 2;
    }
  }
  // Through the name-based factory, a model of another backbone than the one named is an error.
  TrackerOptions o{0, "vggm"};
  o.model = model;
  EXPECT_NE(error_of([&] { create_tracker("ilnet", o); }).find("the model given is 'mobilenetv3'"), std::string::npos);
}

TEST(CnnTrackers, IlnetFollowsASyntheticTargetAndReinitialises) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  auto t = create_tracker("ilnet", TrackerOptions{1});
  auto mean_iou = [&](const std::vector<TrackResult>& r) {
    double s = 0;
    for (std::size_t i = 0; i < r.size(); ++i) s += iou(r[i].box, scene.box(int(i) + 1)) / r.size();
    return s;
  };
  const auto first = run(*t, scene, scene.frames);
  EXPECT_GT(mean_iou(first), 0.6);
  for (const auto& r : first) EXPECT_TRUE(r.located);
  // The same instance again: the same run as a fresh tracker of that seed.
  const auto again = run(*t, scene, scene.frames);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i].box, again[i].box);
}

TEST(CnnTrackers, LostTargetKeepsTheBoxAndSaysSo) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  auto t = create_tracker("ilnet", TrackerOptions{2});
  t->init(scene.frame(0), scene.box(0));
  const TrackResult seen = t->update(scene.frame(1));
  ASSERT_TRUE(seen.located) << "the target is in plain view on frame 2";
  // The target vanishes: a frame of plain grey.
  const cv::Mat blank(scene.height, scene.width, CV_8UC3, cv::Scalar::all(110));
  Box last_located = seen.box;
  bool lost = false;
  for (int i = 0; i < 4 && !lost; ++i) {
    const TrackResult r = t->update(blank);
    if (!r.located) {
      lost = true;
      ASSERT_TRUE(r.score.has_value());
      EXPECT_LT(*r.score, 0.5);
      EXPECT_EQ(r.box, last_located) << "a lost frame must keep the last located box";
    } else {
      last_located = r.box;
    }
  }
  EXPECT_TRUE(lost) << "no loss reported on frames without the target";
  ASSERT_NE(t->diagnostics(), nullptr);
  const auto times = t->diagnostics()->stage_times();
  for (const char* name : {stage::kCandidates, stage::kUpdate, stage::kFirstFrame, stage::kFrames})
    EXPECT_TRUE(times.count(name)) << name;
}

// The first frame's parts (stage::kFirstFrame*) add up to the whole of
// init(), but for the timers' own microseconds, for both trackers; the box
// regressor's only where there is one, the localisation head's only for
// ILNET. They are timed once a sequence, the frames' stages per frame.
TEST(CnnTrackers, FirstFrameStagesAddUpToTheFirstFrame) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  const TrackerOptions ilnet_options = light_ilnet_options(1);
  TrackerOptions without_regression = ilnet_options;
  without_regression.params["box_regression"] = "false";
  MdnetParams mdnet = light_mdnet_params();
  mdnet.box_regression = true, mdnet.box_regression_samples = 100;
  struct Case {
    std::unique_ptr<Tracker> tracker;
    std::vector<const char*> parts;
  };
  Case cases[3];
  cases[0] = {create_tracker("ilnet", ilnet_options),
              {stage::kFirstFrameTrainingData, stage::kFirstFrameObjectHead, stage::kFirstFrameLocalisationHead,
               stage::kFirstFrameBoxRegression}};
  cases[1] = {create_tracker("ilnet", without_regression),
              {stage::kFirstFrameTrainingData, stage::kFirstFrameObjectHead, stage::kFirstFrameLocalisationHead}};
  cases[2] = {create_mdnet(mdnet, 1),
              {stage::kFirstFrameTrainingData, stage::kFirstFrameObjectHead, stage::kFirstFrameBoxRegression}};
  for (auto& [tracker, parts] : cases) {
    tracker->init(scene.frame(0), scene.box(0));
    const auto times = tracker->diagnostics()->stage_times();
    double sum = 0;
    std::size_t first_frame_stages = 0;
    for (const auto& [name, secs] : times) first_frame_stages += stage::per_sequence(name);
    EXPECT_EQ(first_frame_stages, parts.size() + 1) << tracker->name();  // the parts and the whole
    for (const char* name : parts) {
      ASSERT_TRUE(times.count(name)) << tracker->name() << " " << name;
      sum += times.at(name);
    }
    EXPECT_LE(sum, times.at(stage::kFirstFrame)) << tracker->name();
    EXPECT_GT(sum, 0.99 * times.at(stage::kFirstFrame)) << tracker->name();
  }
  EXPECT_TRUE(stage::per_sequence(stage::kFirstFrame));
  EXPECT_FALSE(stage::per_sequence(stage::kCandidates));
  EXPECT_FALSE(stage::per_sequence(stage::kFrames));
}

// The target walks out of the frame: ILNET's boxes stay inside the image
// (never parked on the grey padding beyond it) and it reports the loss.
TEST(CnnTrackers, IlnetBoxesStayInsideTheImageWhenTheTargetLeaves) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  SyntheticScene scene = scene_for_cnn();
  const cv::Mat background = [&] {
    SyntheticScene empty = scene;
    empty.start = {0, 0, 1, 1};  // a one-pixel object: the background alone
    return empty.frame(0);
  }();
  const cv::Mat object = textured_object(cv::Scalar(250, 30, 30));
  auto frame_with_object_at = [&](int x) {
    cv::Mat f = background.clone();
    const cv::Rect r = cv::Rect(x, 60, object.cols, object.rows) & cv::Rect(0, 0, f.cols, f.rows);
    if (r.area() > 0) object(cv::Rect(r.x - x, 0, r.width, r.height)).copyTo(f(r));
    return f;
  };
  auto t = create_tracker("ilnet", light_ilnet_options(3));
  t->init(frame_with_object_at(150), Box{150, 60, 40, 48});
  bool lost_after_exit = false;
  for (int i = 1; i <= 20; ++i) {
    const int x = 150 + 8 * i;  // fully out from frame 12 on
    const TrackResult r = t->update(frame_with_object_at(x));
    EXPECT_GE(r.box.x, -1e-6) << "frame " << i;
    EXPECT_GE(r.box.y, -1e-6) << "frame " << i;
    EXPECT_LE(r.box.x + r.box.w, scene.width + 1e-6) << "frame " << i;
    EXPECT_LE(r.box.y + r.box.h, scene.height + 1e-6) << "frame " << i;
    if (x >= scene.width && !r.located) lost_after_exit = true;
  }
  EXPECT_TRUE(lost_after_exit) << "the target left the frame and the tracker never said so";
}

TEST(CnnTrackers, TypedFactoriesCheckTheParameterRanges) {
  IlnetParams p;
  p.grid_radius = -1;
  EXPECT_NE(error_of([&] { create_ilnet(p); }).find("create_ilnet: parameter grid_radius"), std::string::npos);
  MdnetParams m;
  m.candidates = 0;
  EXPECT_NE(error_of([&] { create_mdnet(m); }).find("create_mdnet: parameter candidates"), std::string::npos);
}

TEST(CnnTrackers, BadBackboneIsAnError) {
  EXPECT_NE(error_of([] { create_tracker("ilnet", TrackerOptions{0, "nosuch", ""}); }).find("unknown backbone"),
            std::string::npos);
  EXPECT_NE(error_of([] { create_tracker("mdnet", TrackerOptions{0, "vggm", "/nonexistent/vgg.mat"}); })
                .find("no such model file"),
            std::string::npos);
}

// Regression on a real OTB sequence (skipped without ../shared): ILNET's
// success AUC on Crossing (0.73 measured at seed 0; CSRT: 0.70).
TEST(CnnTrackers, IlnetRegressionOnCrossing) {
  ILNET_REQUIRE_SHARED();
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const Sequence seq = load_otb_sequence(shared_dir() / "data" / "otb" / "Crossing");
  auto t = create_tracker("ilnet", TrackerOptions{0});
  auto frames = open_frames(seq);
  cv::Mat frame;
  std::vector<Box> boxes;
  frames->next(frame);
  t->init(frame, seq.groundtruth[0]);
  boxes.push_back(seq.groundtruth[0]);
  while (frames->next(frame)) boxes.push_back(t->update(frame).box);
  const double auc = score_sequence(seq.groundtruth, boxes).curves.auc();
  EXPECT_GT(auc, 0.6);
}
