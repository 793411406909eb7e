#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "ilnet/report.hpp"
#include "ilnet/tracker.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

std::vector<Annotation> two_sequences() {
  // As read from files holding "1,1,10,10" and "5,5,20,20".
  return {{"A", std::vector<Box>(4, from_otb({1, 1, 10, 10})), "A/groundtruth_rect.txt", {"SV", "OCC"},
           DatasetFormat::kOtb, {}},
          {"B", std::vector<Box>(2, from_otb({5, 5, 20, 20})), "B/groundtruth_rect.txt", {"SV"},
           DatasetFormat::kOtb, {}}};
}

}  // namespace

TEST(Report, ScoresResultFolderAndReportsLengthMismatch) {
  TempDir dir;
  const auto ann = two_sequences();
  write_file(dir / "A.txt", "1,1,10,10\n1,1,10,10\n6,1,10,10\n1,1,10,10\n");
  write_file(dir / "b.TXT", "5,5,20,20\n5,5,20,20\n");  // case differs: still found
  std::vector<std::string> warnings;
  const SeedResults r = score_result_files(dir.path(), ann, false, warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_DOUBLE_EQ(r.scores.at("A").overlap[2], 50.0 / 150.0);

  write_file(dir / "A.txt", "1,1,10,10\n1,1,10,10\n");
  const SeedResults shorter = score_result_files(dir.path(), ann, false, warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("A.txt: result shorter"), std::string::npos) << warnings[0];
  EXPECT_EQ(shorter.scores.at("A").missing_frames, 2u);
  EXPECT_NE(error_of([&] { score_result_files(dir.path(), ann, true, warnings); }).find("A.txt: result shorter"),
            std::string::npos);

  write_file(dir / "A.txt", "1,1,10,10\n1,1,10,10\n1,1,10,10\n1,1,10,10\n1,1,10,10\n");
  const std::string longer = error_of([&] { score_result_files(dir.path(), ann, false, warnings); });
  EXPECT_NE(longer.find("A.txt: result longer than its ground truth: 5 boxes"), std::string::npos) << longer;

  // A missing sequence is left out (published results often lack one), or
  // an error when strict or when every sequence is missing.
  fs::remove(dir / "A.txt");
  warnings.clear();
  const SeedResults partial = score_result_files(dir.path(), ann, false, warnings);
  EXPECT_EQ(partial.scores.count("A"), 0u);
  EXPECT_EQ(partial.scores.count("B"), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("A.txt: missing; these results are scored on the sequences they have"), std::string::npos)
      << warnings[0];
  EXPECT_NE(error_of([&] { score_result_files(dir.path(), ann, true, warnings); }).find("A.txt: missing result file"),
            std::string::npos);
  TempDir empty;
  EXPECT_NE(error_of([&] { score_result_files(empty.path(), ann, false, warnings); }).find("missing result file"),
            std::string::npos);
  write_file(dir / "A.txt", "1,1,10,10\n1,1,ten,10\n");
  EXPECT_NE(error_of([&] { score_result_files(dir.path(), ann, false, warnings); }).find("A.txt:2:"), std::string::npos);
}

TEST(Report, SeedsGiveMeanAndStdAttributesAverageTheirSequences) {
  const auto ann = two_sequences();
  auto seed_with = [&](const Box& a_box) {
    SeedResults s;
    s.scores["A"] = score_sequence(ann[0].groundtruth, std::vector<Box>(4, a_box));
    s.scores["B"] = score_sequence(ann[1].groundtruth, ann[1].groundtruth);
    s.runs["A"] = {4, 0.3, 0.1, {}, {}, {}, {}};
    s.runs["B"] = {2, 0.1, 0.1, {}, {}, {}, {}};
    return s;
  };
  TrackerResults r{"t", false, {seed_with({1, 1, 10, 10}), seed_with({6, 1, 10, 10})}};
  const TrackerSummary s = summarize(r, ann);
  EXPECT_EQ(s.seeds, 2u);
  const double a0 = score_sequence(ann[0].groundtruth, std::vector<Box>(4, Box{1, 1, 10, 10})).curves.auc();
  const double a1 = score_sequence(ann[0].groundtruth, std::vector<Box>(4, Box{6, 1, 10, 10})).curves.auc();
  const double b = 20.0 / 21.0;
  const double seed_auc0 = (a0 + b) / 2, seed_auc1 = (a1 + b) / 2;
  EXPECT_NEAR(s.auc, (seed_auc0 + seed_auc1) / 2, 1e-12);
  EXPECT_NEAR(s.auc_std, std::abs(seed_auc0 - seed_auc1) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.sequences.at("A").auc, (a0 + a1) / 2, 1e-12);
  EXPECT_NEAR(s.attributes.at("OCC").auc(), (a0 + a1) / 2, 1e-12);
  EXPECT_NEAR(s.attributes.at("SV").auc(), s.auc, 1e-12);
  // (3 + 1) frames after the first, per seed, over 0.4 s per seed.
  ASSERT_TRUE(s.fps.has_value());
  EXPECT_NEAR(*s.fps, 4.0 / 0.4, 1e-9);
}

TEST(Report, RocAucRanksScoresWithTiesCountingHalf) {
  EXPECT_FALSE(roc_auc({}).has_value());
  EXPECT_FALSE(roc_auc({{0.9, true}, {0.8, true}}).has_value());  // no negatives
  EXPECT_DOUBLE_EQ(*roc_auc({{0.9, true}, {0.1, false}}), 1.0);
  EXPECT_DOUBLE_EQ(*roc_auc({{0.1, true}, {0.9, false}}), 0.0);
  EXPECT_DOUBLE_EQ(*roc_auc({{0.5, true}, {0.5, false}}), 0.5);
  // Positives 0.9, 0.4; negatives 0.6, 0.4, 0.1: pairs won 1 + 1 + 1 + 0 + 0.5 + 1 = 4.5 of 6.
  EXPECT_DOUBLE_EQ(*roc_auc({{0.9, true}, {0.4, true}, {0.6, false}, {0.4, false}, {0.1, false}}), 4.5 / 6);
}

// Re-acquisitions: located frames right after a lost one, per run, mean over seeds.
TEST(Report, CountsReacquisitionsPerSeed) {
  const auto ann = two_sequences();
  auto seed_with = [&](std::vector<bool> located) {
    SeedResults s;
    s.scores["A"] = score_sequence(ann[0].groundtruth, ann[0].groundtruth);
    s.scores["B"] = score_sequence(ann[1].groundtruth, ann[1].groundtruth);
    const double nan = std::nan("");
    s.runs["A"] = {4, 0.3, 0.1, {}, {nan, 0.9, 0.8, 0.7}, std::move(located), {}};
    s.runs["B"] = {2, 0.1, 0.1, {}, {nan, 0.7}, {true, false}, {}};
    return s;
  };
  // Seed 0: lost at 2, found at 3, lost at 4; seed 1: lost at 2 and 3, found at 4.
  const TrackerSummary s =
      summarize({"t", false, {seed_with({true, false, true, false}), seed_with({true, false, false, true})}}, ann);
  EXPECT_DOUBLE_EQ(*s.sequences.at("A").reacquisitions, 1.0);
  EXPECT_DOUBLE_EQ(*s.sequences.at("B").reacquisitions, 0.0);  // lost at the end, never found
  EXPECT_DOUBLE_EQ(*s.reacquisitions, 1.0);
  EXPECT_DOUBLE_EQ(*s.lost_frames, 2.0 + 1.0);
  EXPECT_NE(summary_markdown({s}, ann).find("| 3 (1) |"), std::string::npos) << summary_markdown({s}, ann);
}

// A run that stays on the target for two frames and then drifts off: where
// it was lost, what its flags and scores said, and the seed spread.
TEST(Report, RunsReportFirstFailureLostFramesAndConfidence) {
  const auto ann = two_sequences();
  auto seed_with = [&](const Box& last, double last_score, bool last_located) {
    SeedResults s;
    s.scores["A"] = score_sequence(ann[0].groundtruth, {{1, 1, 10, 10}, {1, 1, 10, 10}, {2, 1, 10, 10}, last});
    s.scores["B"] = score_sequence(ann[1].groundtruth, ann[1].groundtruth);
    const double nan = std::nan("");
    s.runs["A"] = {4, 0.3, 0.1, {}, {nan, 0.9, 0.8, last_score}, {true, true, true, last_located}, {}};
    s.runs["B"] = {2, 0.1, 0.1, {}, {nan, 0.7}, {true, true}, {}};
    return s;
  };
  // Seed 0 drifts off at frame 4 believing it (0.95, located); seed 1 says it lost it.
  const TrackerSummary s =
      summarize({"t", false, {seed_with({50, 50, 10, 10}, 0.95, true), seed_with({50, 50, 10, 10}, 0.1, false)}}, ann);
  const auto& a = s.sequences.at("A");
  ASSERT_EQ(a.first_failure.size(), 2u);
  EXPECT_EQ(a.first_failure[0].frame, 4u);
  EXPECT_DOUBLE_EQ(*a.first_failure[0].score, 0.95);
  EXPECT_DOUBLE_EQ(*a.first_failure[1].score, 0.1);
  EXPECT_EQ(s.sequences.at("B").first_failure[0].frame, 0u);  // never lost
  EXPECT_DOUBLE_EQ(*a.lost_frames, 0.5);
  EXPECT_DOUBLE_EQ(*s.lost_frames, 0.5);
  // On target: 0.9, 0.8, 0.7 in both seeds; off: 0.95 and 0.1.
  EXPECT_DOUBLE_EQ(*s.confidence_roc_auc, 0.5);
  EXPECT_DOUBLE_EQ(*s.located_on_target, 1.0);
  EXPECT_DOUBLE_EQ(*s.lost_off_target, 0.5);
  EXPECT_DOUBLE_EQ(a.auc_seed_std, 0.0);  // the same boxes in both seeds
  EXPECT_DOUBLE_EQ(s.sequence_seed_std, 0.0);
  const std::string md = summary_markdown({s}, ann);
  EXPECT_NE(md.find("| A | 4 | 4 (0.95), 4 (0.10) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| B | 2 | -, - |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(summary_json({s}, ann));
  EXPECT_EQ(j.at("trackers").at("t").at("sequences").at("A").at("first_failure")[0].at("frame"), 4);
  EXPECT_DOUBLE_EQ(j.at("trackers").at("t").at("confidence_roc_auc").get<double>(), 0.5);
}

// Published results without a sequence are scored on the others, say so, and
// are compared with the rest on the sequences all have.
TEST(Report, ResultsWithoutASequenceAreScoredOnTheOthers) {
  const auto ann = two_sequences();
  SeedResults full, partial;
  for (const auto& a : ann) full.scores[a.name] = score_sequence(a.groundtruth, a.groundtruth);
  partial.scores["B"] = full.scores["B"];
  const TrackerSummary ours = summarize({"ours", false, {full}}, ann);
  const TrackerSummary published = summarize({"pub", true, {partial}}, ann);
  EXPECT_EQ(published.missing_sequences, std::vector<std::string>{"A"});
  EXPECT_EQ(published.sequences.count("A"), 0u);
  EXPECT_EQ(published.attributes.count("OCC"), 0u);  // only A has it
  EXPECT_NEAR(published.auc, 20.0 / 21.0, 1e-12);
  const std::string md = summary_markdown({ours, published}, ann);
  EXPECT_NE(md.find("pub (published; 1 of 2 sequences)"), std::string::npos) << md;
  EXPECT_NE(md.find("On the 1 sequences every tracker has"), std::string::npos) << md;
  EXPECT_NE(md.find("| A | 4 | 0.952 / 1.000 | - |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(summary_json({ours, published}, ann));
  EXPECT_EQ(j.at("trackers").at("pub").at("missing_sequences"), nlohmann::json::array({"A"}));
  TempDir dir;
  write_plots(dir.path(), {ours, published}, ann);
  EXPECT_TRUE(fs::exists(dir / "success_OCC.png"));
}

TEST(Report, SummaryJsonHasTheDocumentedFields) {
  const auto ann = two_sequences();
  SeedResults seed;
  for (const auto& a : ann) seed.scores[a.name] = score_sequence(a.groundtruth, a.groundtruth);
  const TrackerSummary s = summarize({"t", false, {seed}}, ann);
  const auto j = nlohmann::json::parse(summary_json({s}, ann));
  const auto& t = j.at("trackers").at("t");
  for (const char* key : {"auc", "precision20", "auc_std", "fps", "sequences", "attributes"})
    EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_TRUE(t.at("fps").is_null());  // no timing given
  for (const char* key : {"auc", "precision20", "frames", "fps"}) EXPECT_TRUE(t.at("sequences").at("A").contains(key));
  EXPECT_EQ(t.at("sequences").at("A").at("frames"), 4);
  const std::string md = summary_markdown({s}, ann);
  EXPECT_NE(md.find("| t | 0.952 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Occlusion (OCC)"), std::string::npos);
}

TEST(Report, PlotsAreWrittenAsPng) {
  TempDir dir;
  const auto ann = two_sequences();
  SeedResults seed;
  for (const auto& a : ann) seed.scores[a.name] = score_sequence(a.groundtruth, a.groundtruth);
  write_plots(dir.path(), {summarize({"t", false, {seed}}, ann)}, ann);
  for (const char* f : {"success.png", "precision.png", "success_SV.png", "success_OCC.png"}) {
    ASSERT_TRUE(fs::exists(dir / f)) << f;
    const cv::Mat png = cv::imread((dir / f).string());
    EXPECT_GT(png.cols, 400) << f;
  }
  EXPECT_NE(read_file(dir / "success.gp").find("t [0.952]"), std::string::npos);
}

// The timing table (paper Table I): per-frame stages over frames 2..N of
// every run, the first frame and its parts per run, the baseline's column
// first and the speed-up over it; a part no tracker timed gets no row.
TEST(Report, TimingTableAveragesStagesPerFrameAndTheFirstFramesPerRun) {
  const auto ann = two_sequences();  // 4 and 2 frames: 3 + 1 tracked frames a seed
  auto seed_with = [&](double scale, bool localisation) {
    SeedResults s;
    for (const auto& a : ann) {
      s.scores[a.name] = score_sequence(a.groundtruth, a.groundtruth);
      RunRecord run{a.groundtruth.size(), 0.4, 1.0, {}, {}, {}, {}};
      run.stage_s = {{stage::kCandidates, 0.2 * scale},
                     {stage::kFirstFrame, 1.0 * scale},
                     {stage::kFirstFrameObjectHead, 0.5 * scale}};
      if (localisation) run.stage_s[stage::kFirstFrameLocalisationHead] = 0.25 * scale;
      s.runs[a.name] = run;
    }
    return s;
  };
  const TrackerSummary ilnet = summarize({"ilnet", false, {seed_with(1, true), seed_with(1, true)}}, ann);
  const TrackerSummary mdnet = summarize({"mdnet", false, {seed_with(4, false)}}, ann);
  EXPECT_DOUBLE_EQ(ilnet.stage_s.at(stage::kCandidates), 0.2 * 4 / 8);  // 4 runs, 8 tracked frames
  EXPECT_DOUBLE_EQ(ilnet.stage_s.at(stage::kFirstFrame), 1.0);
  EXPECT_DOUBLE_EQ(ilnet.stage_s.at(stage::kFirstFrameObjectHead), 0.5);
  EXPECT_DOUBLE_EQ(mdnet.stage_s.at(stage::kFirstFrameObjectHead), 2.0);
  const std::string md = summary_markdown({ilnet, mdnet}, ann);
  EXPECT_NE(md.find("| stage | mdnet | ilnet | speed-up |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Candidate processing (s / frame) | 0.4000 | 0.1000 | 4.0x |"), std::string::npos) << md;
  EXPECT_NE(md.find("| First frame training (s / sequence) | 4.0000 | 1.0000 | 4.0x |"), std::string::npos) << md;
  EXPECT_NE(md.find("| - its object head's SGD (s / sequence) | 2.0000 | 0.5000 | 4.0x |"), std::string::npos) << md;
  EXPECT_NE(md.find("| - its localisation head's SGD (s / sequence) | - | 0.2500 | - |"), std::string::npos) << md;
  EXPECT_EQ(md.find("its box regressor"), std::string::npos) << md;
  EXPECT_EQ(md.find("Network update"), std::string::npos) << md;
}
