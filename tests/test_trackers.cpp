#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "ilnet/run.hpp"
#include "ilnet/tracker.hpp"
#include "test_util.hpp"

using namespace ilnet;
using namespace ilnet::test;

TEST(Factory, KnowsItsTrackersAndNamesTheUnknown) {
  const auto names = tracker_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "csrt"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "kcf"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), default_tracker_name()), names.end());
  for (const auto& n : names) EXPECT_EQ(create_tracker(n)->name(), n);
  try {
    create_tracker("nosuch");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown tracker 'nosuch' (available: ilnet, mdnet, csrt, kcf"), std::string::npos)
        << e.what();
  }
}

// --param: names and values are checked, TRACKER.NAME reaches only that
// tracker, and the trackers without parameters refuse any meant for them.
TEST(Factory, ParametersAreCheckedByNameAndValue) {
  auto error_with = [](const std::string& tracker, std::map<std::string, std::string> params) {
    TrackerOptions o;
    o.params = std::move(params);
    return error_of([&] { check_tracker_params(tracker, o); });
  };
  EXPECT_EQ(error_with("ilnet", {{"fine_grid", "4"}, {"keep_first_frame", "true"}, {"fine_scale", "1.1"}}), "");
  EXPECT_NE(error_with("ilnet", {{"bogus", "1"}}).find("ilnet: unknown parameter 'bogus' (known: "), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"fine_grid", "0"}}).find("parameter fine_grid: expected a whole number from 1 to 100"),
            std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"fine_grid", "4x"}}).find("got '4x'"), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"fine_scale", "nan"}}).find("expected a number from 1 to 2"), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"keep_first_frame", "yes"}}).find("expected true or false"), std::string::npos);
  // Lists: comma-separated, each value range-checked.
  EXPECT_EQ(error_with("ilnet", {{"init_scales", "1,1.2,0.8,1.6"}}), "");
  EXPECT_NE(error_with("ilnet", {{"init_scales", ""}}).find("parameter init_scales: expected a number"), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"init_scales", "1,,1.2"}}).find("got ''"), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"init_scales", "1,9"}}).find("expected a number from 0.3 to 3, got '9'"),
            std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"init_scales", "1,1.2,"}}).find("got ''"), std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"init_scales", "0.8,0.9,1,1.1,1.2,1.3,1.4,1.5,1.6"}}).find("at most 8 scales"),
            std::string::npos);
  for (const char* one_sided : {"1", "1,1.2", "0.8,1", "2"})
    EXPECT_NE(error_with("ilnet", {{"init_scales", one_sided}}).find("expected scales below and above 1"),
              std::string::npos) << one_sided;
  EXPECT_NE(error_with("ilnet", {{"init_localisation_per_class", "0"}}).find("init_localisation_per_class: expected"),
            std::string::npos);
  EXPECT_NE(error_with("ilnet", {{"update_localisation", "4"}}).find("update_localisation: expected"), std::string::npos);
  EXPECT_NE(error_with("mdnet", {{"fine_grid", "4"}}).find("mdnet: unknown parameter 'fine_grid'"), std::string::npos);
  EXPECT_EQ(error_with("mdnet", {{"ilnet.fine_grid", "4"}}), "");  // meant for ilnet only
  EXPECT_NE(error_with("csrt", {{"fine_grid", "4"}}).find("csrt: unknown parameter 'fine_grid' (it has none)"),
            std::string::npos);
  EXPECT_EQ(error_with("csrt", {{"ilnet.fine_grid", "4"}}), "");
  // create_tracker() applies what check_tracker_params() checks.
  TrackerOptions bad;
  bad.params = {{"long_term_interval", "0"}};
  EXPECT_THROW(create_tracker("ilnet", bad), Error);
  // Every listed parameter takes its own default back.
  for (const std::string tracker : {"ilnet", "mdnet"}) {
    const auto params = tracker_params(tracker);
    EXPECT_GT(params.size(), 10u) << tracker;
    TrackerOptions o;
    for (const auto& p : params) o.params[p.name] = p.default_value;
    EXPECT_EQ(error_of([&] { check_tracker_params(tracker, o); }), "") << tracker;
  }
  EXPECT_TRUE(tracker_params("csrt").empty());
  EXPECT_THROW(tracker_params("nosuch"), Error);
}

TEST(Factory, InitRejectsBadBoxes) {
  SyntheticScene scene;
  const cv::Mat frame = scene.frame(0);
  for (const auto& name : tracker_names()) {
    auto t = create_tracker(name);
    EXPECT_THROW(t->init(frame, {10, 10, 0, 10}), Error) << name;
    EXPECT_THROW(t->init(frame, {10, 10, 10, -3}), Error) << name;
    EXPECT_THROW(t->init(frame, {500, 10, 10, 10}), Error) << name;
    EXPECT_THROW(t->init(frame, {-30, -30, 10, 10}), Error) << name;
    EXPECT_THROW(t->update(frame), Error) << name;  // no init yet
  }
}

// Both OpenCV trackers follow a textured object moving 2 px/frame.
TEST(OpenCvTrackers, FollowASyntheticTarget) {
  SyntheticScene scene;
  scene.frames = 30;
  for (const std::string name : {"csrt", "kcf"}) {
    auto t = create_tracker(name);
    EXPECT_FALSE(t->provides_score());
    EXPECT_FALSE(tracker_info(name).randomised);
    EXPECT_FALSE(tracker_info(name).score_note.empty());
    t->init(scene.frame(0), scene.box(0));
    double mean_iou = 0;
    for (int i = 1; i < scene.frames; ++i) {
      const TrackResult r = t->update(scene.frame(i));
      EXPECT_FALSE(r.score.has_value());
      EXPECT_TRUE(r.box.valid());
      mean_iou += iou(r.box, scene.box(i)) / (scene.frames - 1);
    }
    EXPECT_GT(mean_iou, 0.6) << name;
  }
}

// init() again on the same instance starts over on the new target.
TEST(OpenCvTrackers, ReinitOnTheSameInstance) {
  SyntheticScene a, b;
  b.seed = 99;
  b.start = {100, 70, 30, 28};
  b.dx = -2;
  b.dy = -1;
  auto t = create_tracker("csrt");
  t->init(a.frame(0), a.box(0));
  for (int i = 1; i < 10; ++i) t->update(a.frame(i));
  t->init(b.frame(0), b.box(0));
  double mean_iou = 0;
  for (int i = 1; i < 10; ++i) mean_iou += iou(t->update(b.frame(i)).box, b.box(i)) / 9;
  EXPECT_GT(mean_iou, 0.6);
}

TEST(OpenCvTrackers, DeterministicAcrossInstances) {
  SyntheticScene scene;
  scene.frames = 12;
  std::vector<Box> runs[2];
  for (auto& run : runs) {
    auto t = create_tracker("csrt", TrackerOptions{123});
    t->init(scene.frame(0), scene.box(0));
    for (int i = 1; i < scene.frames; ++i) run.push_back(t->update(scene.frame(i)).box);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

namespace {

// Reports the located flags it is given, one a frame, on the initial box.
class ScriptedTracker : public Tracker {
 public:
  explicit ScriptedTracker(std::vector<bool> located) : located_(std::move(located)) {}
  void init(const cv::Mat&, const Box& box) override { box_ = box, next_ = 0; }
  TrackResult update(const cv::Mat&) override { return {box_, 0.5, located_.at(next_++)}; }
  std::string name() const override { return "scripted"; }
  bool provides_score() const override { return true; }

 private:
  std::vector<bool> located_;
  std::size_t next_ = 0;
  Box box_;
};

class GreyFrames : public FrameSource {
 public:
  explicit GreyFrames(std::size_t n) : n_(n) {}
  bool next(cv::Mat& frame) override {
    if (given_ == n_) return false;
    ++given_;
    frame = cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(90));
    return true;
  }
  std::optional<std::size_t> size() const override { return n_; }

 private:
  std::size_t n_, given_ = 0;
};

}  // namespace

// Frames 2..7 located, lost, lost, located, lost, located: 3 lost, 2 re-acquired.
TEST(Run, CountsLostFramesAndReacquisitions) {
  ScriptedTracker tracker({true, false, false, true, false, true});
  GreyFrames frames(7);
  TempDir dir;
  RunOptions options;
  options.stats_out = dir / "stats.json";
  const RunSummary s = run_tracker(tracker, frames, {10, 10, 20, 20}, options);
  EXPECT_EQ(s.lost_frames, 3u);
  EXPECT_EQ(s.reacquisitions, 2u);
  const auto j = nlohmann::json::parse(read_file(dir / "stats.json"));
  EXPECT_EQ(j.at("summary").at("reacquisitions").get<int>(), 2);
  EXPECT_EQ(j.at("summary").at("lost_frames").get<int>(), 3);
}

namespace {

// A tracker with two score maps a frame: "coarse" holding p, a NaN cell
// (no candidate) and p / 2; "empty" holding only NaN cells.
class MappedTracker : public Tracker, public TrackerDiagnostics {
 public:
  explicit MappedTracker(std::vector<float> best) : best_(std::move(best)) {}
  void init(const cv::Mat&, const Box& box) override { box_ = box, next_ = 0, maps_.clear(); }
  TrackResult update(const cv::Mat&) override {
    const float p = best_.at(next_++);
    cv::Mat coarse = (cv::Mat_<float>(1, 3) << p / 2, std::nanf(""), p);
    maps_ = {{"coarse", coarse, box_}, {"empty", cv::Mat(2, 2, CV_32F, cv::Scalar(std::nanf(""))), box_}};
    return {box_, 0.5, p > 0.5f};
  }
  std::string name() const override { return "mapped"; }
  bool provides_score() const override { return true; }
  const TrackerDiagnostics* diagnostics() const override { return this; }
  StageTimes stage_times() const override { return {}; }
  std::vector<ScoreMap> score_maps() const override { return maps_; }

 private:
  std::vector<float> best_;
  std::size_t next_ = 0;
  Box box_;
  std::vector<ScoreMap> maps_;
};

}  // namespace

// Each frame's stats name the best candidate of every score map that had one.
TEST(Run, StatsRecordEachScoreMapsBestCandidate) {
  MappedTracker tracker({0.043f, 0.75f});
  GreyFrames frames(3);
  TempDir dir;
  RunOptions options;
  options.stats_out = dir / "stats.json";
  const RunSummary s = run_tracker(tracker, frames, {10, 10, 20, 20}, options);
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_TRUE(s.frames[0].best_candidate.empty());  // frame 1 is given
  ASSERT_EQ(s.frames[1].best_candidate.size(), 1u);  // the all-NaN map has no candidate
  EXPECT_EQ(s.frames[1].best_candidate[0].first, "coarse");
  EXPECT_FLOAT_EQ(float(s.frames[1].best_candidate[0].second), 0.043f);
  const auto j = nlohmann::json::parse(read_file(dir / "stats.json"));
  const auto& per_frame = j.at("per_frame");
  EXPECT_FALSE(per_frame[0].contains("best_candidate"));
  EXPECT_NEAR(per_frame[1].at("best_candidate").at("coarse").get<double>(), 0.043, 1e-6);
  EXPECT_NEAR(per_frame[2].at("best_candidate").at("coarse").get<double>(), 0.75, 1e-6);
  EXPECT_FALSE(per_frame[2].at("best_candidate").contains("empty"));
}

namespace {

class SceneFrames : public FrameSource {
 public:
  explicit SceneFrames(const SyntheticScene& scene) : scene_(scene) {}
  bool next(cv::Mat& frame) override {
    if (given_ == scene_.frames) return false;
    frame = scene_.frame(given_++);
    return true;
  }
  std::optional<std::size_t> size() const override { return std::size_t(scene_.frames); }

 private:
  SyntheticScene scene_;
  int given_ = 0;
};

}  // namespace

// ILNET's stats carry its coarse grid's and fine step's best candidates.
TEST(Run, IlnetStatsRecordCoarseAndFineBestCandidates) {
  SyntheticScene scene;
  scene.frames = 4;
  auto tracker = create_tracker("ilnet", TrackerOptions{1});
  SceneFrames frames(scene);
  TempDir dir;
  RunOptions options;
  options.stats_out = dir / "stats.json";
  run_tracker(*tracker, frames, scene.box(0), options);
  const auto j = nlohmann::json::parse(read_file(dir / "stats.json"));
  for (std::size_t f = 1; f < j.at("per_frame").size(); ++f) {
    const auto& best = j.at("per_frame")[f].at("best_candidate");
    ASSERT_TRUE(best.contains("coarse")) << "frame " << f + 1;
    EXPECT_GE(best.at("coarse").get<double>(), 0.0);
    EXPECT_LE(best.at("coarse").get<double>(), 1.0);
    if (j.at("per_frame")[f].at("located").get<bool>()) {
      EXPECT_TRUE(best.contains("fine")) << "frame " << f + 1;
    }
  }
}
