// Thread counts: TrackerOptions::threads reaches the OpenMP runtime on the
// thread that builds and runs the tracker, and eval divides its threads among
// its jobs.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include <omp.h>

#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "ilnet/threads.hpp"
#include "ilnet/tracker.hpp"
#include "test_util.hpp"
#include "util/threads.hpp"

using namespace ilnet;
using namespace ilnet::test;

namespace {

// What probes saw: for each construction, init and update, the threads
// option the probe was built with and omp_get_max_threads() then.
struct Seen {
  std::mutex mutex;
  std::vector<std::pair<int, int>> calls;  // (option, team size)
  void add(int option, int team) {
    std::lock_guard<std::mutex> lock(mutex);
    calls.push_back({option, team});
  }
  // Team sizes seen by probes built with a non-zero option.
  std::multiset<int> teams(bool with_option = true) {
    std::multiset<int> out;
    for (auto [option, team] : calls)
      if (!with_option || option != 0) out.insert(team);
    return out;
  }
};
Seen seen;

// Keeps the Tracker contract (the factory tests run every registered tracker).
class ProbeTracker : public Tracker {
 public:
  explicit ProbeTracker(int option) : option_(option) { seen.add(option_, omp_get_max_threads()); }
  void init(const cv::Mat& frame, const Box& box) override {
    seen.add(option_, omp_get_max_threads());
    check_init_box(box, frame.cols, frame.rows, "initial box");
    box_ = box;
    initialised_ = true;
  }
  TrackResult update(const cv::Mat&) override {
    seen.add(option_, omp_get_max_threads());
    if (!initialised_) throw Error("omp_probe: update() before init()");
    return {box_, std::nullopt, true};
  }
  std::string name() const override { return "omp_probe"; }
  bool provides_score() const override { return false; }

 private:
  int option_;
  Box box_;
  bool initialised_ = false;
};

const bool kRegistered = [] {
  register_tracker("omp_probe", [](const TrackerOptions& o) { return std::make_unique<ProbeTracker>(o.threads); },
                   TrackerInfo{false, "a test probe", "", ""});
  return true;
}();

// Builds the probe with `threads` and runs init and two updates.
void run_probe(int threads) {
  auto t = create_tracker("omp_probe", TrackerOptions{0, "", "", threads});
  const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar::all(0));
  t->init(frame, {1, 1, 4, 4});
  t->update(frame);
  t->update(frame);
}

}  // namespace

TEST(Threads, AvailableCpusIsTheAffinityMask) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(available_cpus(), CPU_COUNT(&set));
}

TEST(Threads, TrackerRunsWithItsThreadCountAndRestoresTheCaller) {
  const int before = omp_get_max_threads();
  for (int threads : {1, 3, 5}) {
    seen.calls.clear();
    run_probe(threads);
    EXPECT_EQ(seen.teams(), (std::multiset<int>{threads, threads, threads, threads})) << threads;
    EXPECT_EQ(omp_get_max_threads(), before) << "the calling thread's setting must be left as it was";
  }
  // 0: the calling thread's own setting, untouched.
  omp_set_num_threads(2);
  seen.calls.clear();
  run_probe(0);
  EXPECT_EQ(seen.teams(false), (std::multiset<int>{2, 2, 2, 2}));
  omp_set_num_threads(before);
  EXPECT_THROW(run_probe(-1), Error);
}

// Threads that keep `n` CPUs busy for their lifetime.
class Spinners {
 public:
  explicit Spinners(int n) {
    for (int i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        while (!stop_.load(std::memory_order_relaxed)) {
        }
      });
  }
  ~Spinners() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

bool affinity_is_every_cpu() { return available_cpus() == int(sysconf(_SC_NPROCESSORS_ONLN)); }

TEST(Threads, AdaptiveTeamStaysWithinItsBoundsAndYieldsToBusyThreads) {
  for (int most : {1, 2, 7}) {
    AdaptiveTeam team(most);
    for (int i = 0; i < 8; ++i) {
      const int n = team.next();
      EXPECT_GE(n, 1);
      EXPECT_LE(n, most);
    }
  }
  if (!affinity_is_every_cpu()) GTEST_SKIP() << "contention is counted only where the process may use every CPU";
  // As many busy threads as CPUs: every one of them contends.
  const int cpus = available_cpus();
  Spinners busy(cpus);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_GE(contending_tasks(), cpus - 1);  // a spinner may be off its CPU at the moment of the count
  AdaptiveTeam team(cpus);
  int n = 0;
  for (int i = 0; i < 5; ++i) n = team.next();
  EXPECT_EQ(n, 1);
  // A tracker built with adaptive threads runs with that team.
  seen.calls.clear();
  auto t = create_tracker("omp_probe", TrackerOptions{0, "", "", cpus, true});
  const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar::all(0));
  t->init(frame, {1, 1, 4, 4});
  for (int i = 0; i < 5; ++i) t->update(frame);
  EXPECT_EQ(seen.calls.back().second, 1) << "beside " << cpus << " busy threads";
}

TEST(Threads, EvalDividesItsThreadsAmongItsJobs) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 4;
  for (const char* name : {"A", "B", "C"}) scene.write_otb(dir / "data" / name);
  struct Case {
    int threads, jobs;
    std::vector<int> per_run;  // the third run, started after the first two, takes the share of a finished job
  };
  // 3 sequences: with --jobs 3 or more all start at once.
  for (const Case& c : {Case{4, 1, {4, 4, 4}}, Case{4, 2, {2, 2, 4}}, Case{5, 2, {2, 2, 5}}, Case{2, 3, {1, 1, 1}},
                        Case{6, 8, {2, 2, 2}}, Case{1, 2, {1, 1, 1}}}) {
    seen.calls.clear();
    EvalOptions o;
    o.dataset = dir / "data";
    o.trackers = {"omp_probe"};
    o.out = dir / ("out" + std::to_string(c.threads) + "_" + std::to_string(c.jobs));
    o.jobs = c.jobs;
    o.threads = c.threads;
    run_evaluation(o);
    // Construction, init and 3 updates per sequence, each with its run's share.
    std::multiset<int> expected, options;
    for (int t : c.per_run)
      for (int k = 0; k < 5; ++k) expected.insert(t);
    EXPECT_EQ(seen.teams(), expected) << c.threads << " threads, " << c.jobs << " jobs";
    for (auto [option, team] : seen.calls) {
      if (option != 0) options.insert(option);
      EXPECT_TRUE(option == 0 || option == team) << option << " " << team;
    }
    EXPECT_EQ(options.size(), 15u);
  }
}

// A CNN tracker's results do not depend on its thread count (checked here for
// 1 vs 2 vs 3 threads; oneDNN splits these shapes' reductions the same way).
TEST(Threads, IlnetGivesTheSameResultsWithOneTwoAndThreeThreads) {
  SyntheticScene scene;
  scene.frames = 6;
  std::vector<std::vector<std::pair<Box, double>>> runs;
  for (int threads : {1, 2, 3}) {
    auto t = create_tracker("ilnet", TrackerOptions{4, "", "", threads});
    t->init(scene.frame(0), scene.box(0));
    runs.emplace_back();
    for (int i = 1; i < scene.frames; ++i) {
      const TrackResult r = t->update(scene.frame(i));
      runs.back().push_back({r.box, r.score.value_or(-1)});
    }
  }
  for (std::size_t k = 1; k < runs.size(); ++k)
    for (std::size_t i = 0; i < runs[0].size(); ++i) {
      EXPECT_EQ(runs[k][i].first, runs[0][i].first) << "threads " << k + 1 << ", frame " << i + 2;
      EXPECT_NEAR(runs[k][i].second, runs[0][i].second, thread_score_tolerance())
          << "threads " << k + 1 << ", frame " << i + 2;
    }
}
