#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "ilnet/tracker.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

// A randomised stand-in: the initial box moved by seeded noise every frame.
class JitterTracker : public Tracker {
 public:
  explicit JitterTracker(std::uint64_t seed) : rng_(seed) {}
  void init(const cv::Mat& frame, const Box& box) override {
    check_init_box(box, frame.cols, frame.rows, "initial box");
    box_ = box;
    initialised_ = true;
  }
  TrackResult update(const cv::Mat&) override {
    if (!initialised_) throw Error("jitter: update() before init()");
    std::normal_distribution<double> d(0, 2);
    Box b = box_;
    b.x += d(rng_);
    b.y += d(rng_);
    return {b, 0.75, true};
  }
  std::string name() const override { return "jitter"; }
  bool provides_score() const override { return true; }

 private:
  std::mt19937_64 rng_;
  Box box_;
  bool initialised_ = false;
};

const bool kRegistered = [] {
  register_tracker("jitter", [](const TrackerOptions& o) { return std::make_unique<JitterTracker>(o.seed); },
                   TrackerInfo{true, "", "", ""});
  return true;
}();

EvalOptions options_for(const fs::path& data, const fs::path& out) {
  EvalOptions o = jitter_and_kcf(data, out, 3, 10);
  o.jobs = 2;
  return o;
}

}  // namespace

TEST(Evaluate, RandomisedTrackersRunOncePerSeed) {
  ASSERT_TRUE(kRegistered);
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 8;
  scene.write_otb(dir / "data" / "A");
  scene.write_otb(dir / "data" / "B");
  const EvalReport report = run_evaluation(options_for(dir / "data", dir / "out"));
  ASSERT_EQ(report.trackers.size(), 2u);
  const TrackerSummary& jitter = report.trackers[0];
  EXPECT_EQ(jitter.name, "jitter");
  EXPECT_EQ(jitter.seeds, 3u);
  EXPECT_GT(jitter.auc_std, 0.0);
  EXPECT_EQ(report.trackers[1].seeds, 1u);
  EXPECT_EQ(report.trackers[1].auc_std, 0.0);
  for (const char* f : {"jitter/A.txt", "jitter/seed2/A.txt", "jitter/seed3/B.txt", "kcf/A.txt"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "out" / "kcf" / "seed2"));
  const auto stats = nlohmann::json::parse(read_file(dir / "out" / "jitter" / "seed2" / "A.stats.json"));
  EXPECT_EQ(stats.at("seed"), 11);
  EXPECT_EQ(stats.at("per_frame")[3].at("score"), 0.75);
  // Seeds differ from each other...
  EXPECT_NE(read_file(dir / "out" / "jitter" / "A.txt"), read_file(dir / "out" / "jitter" / "seed2" / "A.txt"));
  // ...and the same seed gives the same boxes.
  run_evaluation(options_for(dir / "data", dir / "again"));
  for (const char* f : {"jitter/A.txt", "jitter/seed2/A.txt", "jitter/seed3/B.txt"})
    EXPECT_EQ(read_file(dir / "out" / f), read_file(dir / "again" / f)) << f;
}

TEST(Evaluate, ChecksNamesAndExternalFoldersBeforeWork) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 3;
  scene.write_otb(dir / "data" / "A");
  EvalOptions o = options_for(dir / "data", dir / "out");
  o.trackers = {"kcf", "nosuch"};
  EXPECT_THROW(run_evaluation(o), Error);
  o.trackers = {"kcf"};
  o.external = {{"Pub", dir / "missing"}};
  try {
    run_evaluation(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing: no such results folder"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A CNN tracker's model is read once for all its runs; one that cannot be
// read fails that tracker's runs with its error, and the others still run.
TEST(Evaluate, AnUnreadableModelFailsItsTrackersRunsOnly) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 3;
  scene.write_otb(dir / "data" / "A");
  scene.write_otb(dir / "data" / "B");
  EvalOptions o = options_for(dir / "data", dir / "out");
  o.trackers = {"kcf", "ilnet"};
  o.seeds = 1;
  o.backbone_model = (dir / "none.json").string();
  const EvalReport report = run_evaluation(o);
  ASSERT_EQ(report.failed.size(), 2u);
  for (const auto& f : report.failed) {
    EXPECT_EQ(f.tracker, "ilnet");
    EXPECT_NE(f.error.find("none.json"), std::string::npos) << f.error;
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "kcf" / "A.txt"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
}
