// ilnet eval over the benchmarks' layouts: each scored by its toolkit's
// measures, test splits run and exported unscored, and the server formats.
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dataset_layouts.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

EvalOptions options(const fs::path& data, const fs::path& out) { return jitter_and_kcf(data, out, 2); }

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

TEST(EvalDatasets, Got10kIsScoredByAoAndExportedForItsServer) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path data = write_got10k(src, dir / "val", false);
  const EvalReport report = run_evaluation(options(data, dir / "out"));
  ASSERT_TRUE(report.failed.empty());
  const auto summary = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  EXPECT_EQ(summary.at("dataset_format"), "got10k");
  const std::string seq = "GOT-10k_Val_000001";
  for (const char* tracker : {"jitter", "kcf"}) {
    const auto& t = summary.at("trackers").at(tracker);
    ASSERT_TRUE(t.contains("got10k")) << tracker;
    // AO by hand from the run's boxes: frames 2..N, less the absent frame 5 and the cover-0 frame 7.
    const int seeds = std::string(tracker) == "jitter" ? 2 : 1;
    double ao = 0;
    for (int s = 0; s < seeds; ++s) {
      const auto boxes = read_box_file(result_dir(dir / "out", tracker, s) / (seq + ".txt"));
      double sum = 0;
      int n = 0;
      for (std::size_t i = 1; i < boxes.size(); ++i)
        if (i != 4 && i != 6) sum += got10k_iou(boxes[i], src.boxes[i], 160, 120), ++n;
      ao += sum / n / seeds;
    }
    EXPECT_NEAR(t.at("got10k").at("ao").get<double>(), ao, 1e-6) << tracker;
    EXPECT_EQ(t.at("got10k").at("frames"), 5);
    // The server's files: one per seed (the toolkit's repetitions), and the times, a column each.
    const fs::path exported = dir / "out" / "export" / "got10k" / tracker / seq;
    for (int s = 0; s < seeds; ++s) {
      const fs::path file = exported / (seq + "_00" + std::to_string(s + 1) + ".txt");
      EXPECT_EQ(read_file(file), read_file(result_dir(dir / "out", tracker, s) / (seq + ".txt"))) << file;
    }
    EXPECT_FALSE(fs::exists(exported / (seq + "_00" + std::to_string(seeds + 1) + ".txt")));
    const auto times = lines_of(exported / (seq + "_time.txt"));
    ASSERT_EQ(times.size(), src.frames.size());
    EXPECT_EQ(std::count(times[0].begin(), times[0].end(), ','), seeds - 1) << times[0];
  }
  EXPECT_NE(read_file(dir / "out" / "summary.md").find("| AO | SR0.5 | SR0.75 |"), std::string::npos);
}

TEST(EvalDatasets, ATestSplitRunsUnscoredAndIsExported) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path data = write_got10k(src, dir / "test", true);
  EvalOptions o = options(data, dir / "out");
  o.trackers = {"kcf"};
  const EvalReport report = run_evaluation(o);
  ASSERT_EQ(report.trackers.size(), 1u);
  EXPECT_FALSE(report.trackers[0].scored);
  EXPECT_TRUE(report.trackers[0].fps.has_value());
  const auto summary = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  EXPECT_EQ(summary.at("unscored_sequences"), nlohmann::json::array({"GOT-10k_Test_000001"}));
  EXPECT_FALSE(summary.at("trackers").at("kcf").at("scored").get<bool>());
  EXPECT_NE(read_file(dir / "out" / "summary.md").find("first frame's box only"), std::string::npos);
  const fs::path file = dir / "out" / "export" / "got10k" / "kcf" / "GOT-10k_Test_000001" / "GOT-10k_Test_000001_001.txt";
  EXPECT_EQ(count_lines(file), src.frames.size());
  // Scoring results against it is refused with the reason.
  const auto r = run_ilnet("score --dataset " + q(data) + " -r " + q(dir / "out" / "kcf"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("first frame's box only"), std::string::npos) << r.err;
}

TEST(EvalDatasets, LasotIsScoredByPysotsRulesWithNormalisedPrecision) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path data = write_lasot(src, dir / "LaSOT");
  EvalOptions o = options(data, dir / "out");
  o.trackers = {"kcf"};
  const EvalReport report = run_evaluation(o);
  ASSERT_EQ(report.trackers.size(), 1u);
  // The same files scored by hand with pysot's rules.
  const auto boxes = read_box_file(dir / "out" / "kcf" / "cat-2.txt");
  std::vector<std::uint8_t> absent(src.frames.size(), 0);
  absent[3] = absent[5] = 1;
  const SequenceScore s = score_sequence(src.boxes, boxes, {Protocol::kPysot, absent, 0, 0});
  EXPECT_DOUBLE_EQ(report.trackers[0].auc, s.curves.auc());
  EXPECT_DOUBLE_EQ(report.trackers[0].norm_precision_auc, s.curves.norm_precision_auc());
  EXPECT_LE(report.trackers[0].curves.success[0], 6.0 / 8);  // the absent frames never count
  const auto summary = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  EXPECT_NE(summary.at("protocol").get<std::string>().find("pysot"), std::string::npos);
  EXPECT_TRUE(summary.at("trackers").at("kcf").contains("norm_precision_auc"));
  EXPECT_NE(read_file(dir / "out" / "summary.md").find("N.Prec AUC"), std::string::npos);
}

TEST(EvalDatasets, CliReadsTrackingNetAndWritesItsZipReadyFolder) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path data = write_trackingnet(src, dir / "TEST", true);
  const auto r = run_ilnet("eval --dataset " + q(data) + " --trackers kcf --out " + q(dir / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("submit"), std::string::npos) << r.out;
  const fs::path file = dir / "out" / "export" / "trackingnet" / "kcf" / "clip.txt";
  EXPECT_EQ(read_file(file), read_file(dir / "out" / "kcf" / "clip.txt"));
  // --format names the layout; a wrong one is a one-line error naming the folder.
  const auto wrong = run_ilnet("eval --dataset " + q(data) + " --format lasot --trackers kcf --out " + q(dir / "o2"));
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_NE(wrong.err.find("contains no lasot sequences"), std::string::npos) << wrong.err;
  const auto unknown = run_ilnet("eval --dataset " + q(data) + " --export votx --trackers kcf --out " + q(dir / "o3"));
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("unknown result format 'votx'"), std::string::npos) << unknown.err;
  // An export asked for on another dataset is written too.
  const fs::path got = write_got10k(src, dir / "val", false);
  const auto both = run_ilnet("eval --dataset " + q(got) + " --export trackingnet --trackers kcf --out " + q(dir / "o4"));
  ASSERT_EQ(both.exit_code, 0) << both.err;
  EXPECT_TRUE(fs::exists(dir / "o4" / "export" / "trackingnet" / "kcf" / "GOT-10k_Val_000001.txt"));
  EXPECT_TRUE(fs::exists(dir / "o4" / "export" / "got10k" / "kcf" / "GOT-10k_Val_000001" / "GOT-10k_Val_000001_time.txt"));
}

TEST(EvalDatasets, ShardsOfAGot10kEvaluationMergeIntoTheSameSummaryAndExport) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path data = write_got10k(src, dir / "val", false);
  EvalOptions whole = options(data, dir / "whole");
  run_evaluation(whole);
  for (int k = 1; k <= 2; ++k) {
    EvalOptions part = options(data, dir / "shards");
    part.shard = k, part.shards = 2;
    run_evaluation(part);
  }
  EvalOptions merge;
  merge.merge = {dir / "shards"};
  merge.out = dir / "merged";
  const EvalReport merged = merge_evaluation(merge);
  const EvalReport alone = merge_evaluation([&] { EvalOptions m = merge; m.merge = {dir / "whole"}; m.out = dir / "again"; return m; }());
  ASSERT_EQ(merged.trackers.size(), 2u);
  ASSERT_TRUE(merged.trackers[0].got10k && alone.trackers[0].got10k);
  EXPECT_DOUBLE_EQ(merged.trackers[0].got10k->ao, alone.trackers[0].got10k->ao);
  const std::string f = "export/got10k/jitter/GOT-10k_Val_000001/GOT-10k_Val_000001_002.txt";
  EXPECT_EQ(read_file(dir / "merged" / f), read_file(dir / "whole" / f));
}
