#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "ilnet/report.hpp"
#include "test_util.hpp"

using namespace ilnet;
using namespace ilnet::test;

namespace {

std::vector<Annotation> two_sequences() {
  return {{"A", std::vector<Box>(4, Box{1, 1, 10, 10}), "A/groundtruth_rect.txt", {"SV", "OCC"}},
          {"B", std::vector<Box>(2, Box{5, 5, 20, 20}), "B/groundtruth_rect.txt", {"SV"}}};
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

  fs::remove(dir / "A.txt");
  EXPECT_NE(error_of([&] { score_result_files(dir.path(), ann, false, warnings); }).find("A.txt: missing result file"),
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
    s.timing["A"] = {4, 0.3, 0.1, {}};
    s.timing["B"] = {2, 0.1, 0.1, {}};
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
