// Evaluations at scale: runs written atomically, --resume after a kill,
// shards balanced by frames, and their merge into the one summary.
#include <atomic>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "eval/shards.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

// Three sequences of different lengths (the partition weighs frames).
fs::path write_dataset(const TempDir& dir) {
  for (const auto& [name, frames] : {std::pair{"A", 9}, std::pair{"B", 4}, std::pair{"C", 6}}) {
    SyntheticScene scene;
    scene.frames = frames;
    scene.write_otb(dir / "data" / name);
  }
  return dir / "data";
}

// "jitter" with 2 seeds and KCF: 9 runs.
EvalOptions options(const fs::path& data, const fs::path& out) { return jitter_and_kcf(data, out, 2, 4); }

// summary.json without what depends on wall time.
nlohmann::json scores_of(const fs::path& summary) {
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& j) {
    if (!j.is_object()) return;
    j.erase("fps");
    j.erase("stage_s");
    for (auto& [key, value] : j.items()) strip(value);
  };
  nlohmann::json j = nlohmann::json::parse(read_file(summary));
  strip(j);
  return j;
}

}  // namespace

TEST(Shards, PartitionIsBalancedByFramesCompleteAndDeterministic) {
  std::vector<eval::RunKey> runs;
  for (std::size_t f : {100, 7, 50, 50, 3, 90, 10, 10, 40, 1}) runs.push_back({"t", 0, 0, std::to_string(runs.size()), f});
  std::vector<int> owner(runs.size(), 0);
  std::vector<std::size_t> load;
  for (int k = 1; k <= 3; ++k) {
    const auto mine = eval::shard_runs(runs, k, 3);
    EXPECT_EQ(mine, eval::shard_runs(runs, k, 3));
    std::size_t frames = 0;
    for (std::size_t i : mine) ++owner[i], frames += runs[i].frames;
    load.push_back(frames);
  }
  for (int o : owner) EXPECT_EQ(o, 1);
  // Longest first onto the lightest (the lowest of equals), by hand: 100 -> 1;
  // 90 -> 2; 50 -> 3; 50 -> 3; 40 -> 2 (loads 100, 130, 100); 10 -> 1;
  // 10 -> 3; 7 -> 1; 3 -> 3; 1 -> 3.
  EXPECT_EQ(load, (std::vector<std::size_t>{117, 130, 114}));
  EXPECT_THROW(eval::shard_runs(runs, 4, 3), Error);
  EXPECT_THROW(eval::shard_runs(runs, 0, 3), Error);
}

// A killed evaluation restarted with --resume does only what is left and
// writes the summary of an uninterrupted one.
TEST(Shards, ResumeAfterAKillGivesTheUninterruptedSummary) {
  TempDir dir;
  const fs::path data = write_dataset(dir);
  run_evaluation(options(data, dir / "whole"));

  // Stopped after two finished runs (as SIGTERM does), then a run "killed"
  // mid-way: its .part files and a cut stats file, and one run's stats lost.
  std::atomic<int> stop{0};
  int finished = 0;
  EvalOptions o = options(data, dir / "cut");
  o.stop = &stop;
  o.log = [&](const std::string& line) {
    if (line.rfind("[", 0) == 0 && ++finished == 2) stop = 15;
  };
  EXPECT_EQ(run_evaluation(o).interrupted_by, 15);
  EXPECT_FALSE(fs::exists(dir / "cut" / "summary.json"));
  write_file(dir / "cut" / "kcf" / "C.txt.part", "1,1,5,5\n");
  write_file(dir / "cut" / "kcf" / "C.stats.json", "{\"summary\": {");
  o.stop = nullptr;
  std::vector<std::string> log;
  o.log = [&](const std::string& line) { log.push_back(line); };
  o.resume = true;
  run_evaluation(o);
  int kept = 0, ran = 0;
  for (const auto& line : log) kept += line.rfind("kept ", 0) == 0, ran += line.rfind("[", 0) == 0;
  EXPECT_EQ(kept, 2);
  EXPECT_EQ(ran, 7);
  EXPECT_EQ(scores_of(dir / "cut" / "summary.json"), scores_of(dir / "whole" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "cut" / "kcf" / "C.txt.part"));
  // Everything complete: a second resume runs nothing.
  log.clear();
  run_evaluation(o);
  for (const auto& line : log) EXPECT_NE(line.rfind("[", 0), 0u) << line;
}

TEST(Shards, TwoShardsMergeIntoTheSingleProcessSummary) {
  TempDir dir;
  const fs::path data = write_dataset(dir);
  run_evaluation(options(data, dir / "whole"));
  for (int k = 1; k <= 2; ++k) {
    EvalOptions o = options(data, dir / ("s" + std::to_string(k)));
    o.shard = k, o.shards = 2;
    run_evaluation(o);
    EXPECT_TRUE(fs::exists(dir / ("s" + std::to_string(k)) / ("shard-" + std::to_string(k) + "-of-2.json")));
    EXPECT_FALSE(fs::exists(dir / ("s" + std::to_string(k)) / "summary.json"));
  }
  EvalOptions m;
  m.merge = {dir / "s1", dir / "s2"};
  m.out = dir / "merged";
  const EvalReport merged = merge_evaluation(m);
  EXPECT_EQ(merged.trackers.size(), 2u);
  EXPECT_EQ(scores_of(dir / "merged" / "summary.json"), scores_of(dir / "whole" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "merged" / "summary.md"));

  // Two shards writing into one folder merge the same.
  for (int k = 1; k <= 2; ++k) {
    EvalOptions o = options(data, dir / "shared");
    o.shard = k, o.shards = 2;
    run_evaluation(o);
  }
  m.merge = {dir / "shared"};
  m.out = dir / "merged2";
  merge_evaluation(m);
  EXPECT_EQ(scores_of(dir / "merged2" / "summary.json"), scores_of(dir / "whole" / "summary.json"));
}

TEST(Shards, MergeRefusesMissingRepeatedAndForeignShards) {
  TempDir dir;
  const fs::path data = write_dataset(dir);
  EvalOptions o = options(data, dir / "s1");
  o.trackers = {"kcf"};
  o.shard = 1, o.shards = 2;
  run_evaluation(o);
  EvalOptions m;
  m.out = dir / "merged";
  m.merge = {dir / "s1"};
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("shard 2 of 2 is missing"), std::string::npos);
  fs::copy(dir / "s1", dir / "again", fs::copy_options::recursive);
  m.merge = {dir / "s1", dir / "again"};
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("repeats shard 1"), std::string::npos);
  o.out = dir / "s2";
  o.shard = 2;
  o.seeds = 3;  // KCF runs once whatever --seeds says, but the options differ
  run_evaluation(o);
  m.merge = {dir / "s1", dir / "s2"};
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("belongs to another evaluation"), std::string::npos);
  o.seeds = 2;
  run_evaluation(o);
  fs::remove(dir / "s2" / "shard-2-of-2.json");
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("s2: holds no shard-K-of-N.json"), std::string::npos);
  run_evaluation(o);
  // A run's stats lost after the shard finished: named in the error.
  for (const auto& entry : fs::directory_iterator(dir / "s2" / "kcf"))
    if (entry.path().extension() == ".json") fs::remove(entry.path());
  const std::string lost = error_of([&] { merge_evaluation(m); });
  EXPECT_NE(lost.find("stats.json: missing"), std::string::npos) << lost;
  // A shard that did not finish (its manifest is written "complete": false
  // when it starts) is refused; so is --resume under other options.
  {
    auto j = nlohmann::json::parse(read_file(dir / "s1" / "shard-1-of-2.json"));
    j["complete"] = false;
    write_file(dir / "s1" / "shard-1-of-2.json", j.dump());
  }
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("did not finish"), std::string::npos);
  o.resume = true;
  o.first_seed = 7;
  EXPECT_NE(error_of([&] { run_evaluation(o); }).find("other options: --resume would mix"), std::string::npos);
  m.merge = {dir / "nowhere"};
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("no such folder"), std::string::npos);
  m.merge = {dir / "data"};
  EXPECT_NE(error_of([&] { merge_evaluation(m); }).find("holds no shard-K-of-N.json"), std::string::npos);
}

// The same through the CLI, as a Slurm array's tasks and its merge job run it.
TEST(Shards, CliShardsAndMergeAndTheirErrors) {
  TempDir dir;
  const fs::path data = write_dataset(dir);
  const std::string common = "eval -d " + q(data) + " --trackers kcf,csrt --jobs 2";
  ASSERT_EQ(run_ilnet(common + " --out " + q(dir / "whole")).exit_code, 0);
  for (int k = 1; k <= 2; ++k) {
    const auto r = run_ilnet(common + " --shard " + std::to_string(k) + "/2 --out " + q(dir / ("s" + std::to_string(k))));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("wrote shard " + std::to_string(k) + " of 2"), std::string::npos) << r.out;
  }
  const auto merged = run_ilnet("eval --merge " + q(dir / "s1") + " --merge " + q(dir / "s2") + " --out " + q(dir / "m"));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(scores_of(dir / "m" / "summary.json"), scores_of(dir / "whole" / "summary.json"));
  // --resume over a finished evaluation keeps every run.
  const auto resumed = run_ilnet(common + " --resume --out " + q(dir / "whole"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(std::count(resumed.err.begin(), resumed.err.end(), '['), 0) << resumed.err;

  expect_clean_error(run_ilnet(common + " --shard 3/2 --out " + q(dir / "x")), {"--shard", "1 <= K <= N", "3/2"});
  expect_clean_error(run_ilnet(common + " --shard two --out " + q(dir / "x")), {"--shard", "'two'"});
  expect_clean_error(run_ilnet("eval --merge " + q(dir / "s1") + " --out " + q(dir / "x")), {"shard 2 of 2 is missing"});
  expect_clean_error(run_ilnet("eval --trackers kcf --out " + q(dir / "x")), {"--dataset", "required"});
}
