// End-to-end tests of the ilnet binary: outputs, and one clear error line with
// a non-zero exit for each kind of bad input.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ilnet/data.hpp"
#include "ilnet/tracker.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;


TEST(Cli, TrackWritesBoxesStatsAndVideo) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S");
  const auto r = run_ilnet("track " + q(seq) + " --tracker csrt --out " + q(dir / "out/boxes.txt") + " --stats " +
                           q(dir / "out/stats.json") + " --video-out " + q(dir / "out/video.avi") + " --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("15 frames"), std::string::npos) << r.out;
  const auto boxes = read_box_file(dir / "out/boxes.txt");
  ASSERT_EQ(boxes.size(), 15u);
  EXPECT_EQ(boxes[0], SyntheticScene{}.box(0));  // frame 1 = the initial box
  EXPECT_EQ(read_file(dir / "out/boxes.txt").substr(0, read_file(dir / "out/boxes.txt").find('\n')),
            format_box(to_otb(SyntheticScene{}.box(0))));  // written 1-based
  const auto stats = nlohmann::json::parse(read_file(dir / "out/stats.json"));
  EXPECT_EQ(stats.at("tracker"), "csrt");
  EXPECT_EQ(stats.at("seed"), 3);
  EXPECT_EQ(stats.at("score_available"), false);
  EXPECT_FALSE(stats.at("score_note").get<std::string>().empty());
  const auto& summary = stats.at("summary");
  EXPECT_EQ(summary.at("frames"), 15);
  EXPECT_GT(summary.at("fps").get<double>(), 0);
  EXPECT_GT(summary.at("first_frame_s").get<double>(), 0);
  EXPECT_GT(summary.at("peak_rss_mb").get<double>(), 1);
  ASSERT_EQ(stats.at("per_frame").size(), 15u);
  EXPECT_TRUE(stats.at("per_frame")[4].at("score").is_null());
  EXPECT_TRUE(stats.at("per_frame")[4].contains("located"));
  EXPECT_TRUE(stats.at("per_frame")[4].contains("ms"));
  cv::VideoCapture video((dir / "out/video.avi").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(int(video.get(cv::CAP_PROP_FRAME_COUNT)), 15);
}

TEST(Cli, TrackVideoAndImageFolderWithInit) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 10;
  scene.write_video(dir / "clip.avi");
  const Box init = scene.box(0);
  auto r = run_ilnet("track " + q(dir / "clip.avi") + " --init " + format_file_box(init) + " -o " + q(dir / "v.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines(dir / "v.txt"), 10u);
  EXPECT_EQ(read_box_file(dir / "v.txt")[0], init);
  // Boxes on stdout when --out is not given.
  scene.write_otb(dir / "S");
  r = run_ilnet("track " + q(dir / "S" / "img") + " --tracker kcf --init " + format_file_box(init) + " --max-frames 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5);
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), format_file_box(init));
}

TEST(Cli, UnreadableFrameKeepsTheBoxesAlreadyWritten) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 10);
  write_file(seq / "img" / "0007.jpg", "corrupt");
  const auto r = run_ilnet("track " + q(seq) + " --out " + q(dir / "b.txt") + " --stats " + q(dir / "s.json"));
  expect_clean_error(r, {(seq / "img" / "0007.jpg").string(), "cannot be read"});
  EXPECT_EQ(count_lines(dir / "b.txt"), 6u);
  const auto stats = nlohmann::json::parse(read_file(dir / "s.json"));
  EXPECT_NE(stats.at("error").get<std::string>().find("0007.jpg"), std::string::npos);
  EXPECT_EQ(stats.at("summary").at("frames"), 6);
}

TEST(Cli, MissingFrameInSequence) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 8);
  fs::remove(seq / "img" / "0005.jpg");
  expect_clean_error(run_ilnet("track " + q(seq)), {(seq / "img" / "0005.jpg").string(), "missing frame 5"});
}

TEST(Cli, MalformedAndShortGroundTruth) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 8);
  const fs::path gt = seq / "groundtruth_rect.txt";
  write_file(gt, "41,31,24,32\n43,32,24,32\n45;33;x;32\n");
  expect_clean_error(run_ilnet("track " + q(seq)), {gt.string() + ":3:", "'x' is not a number"});
  write_file(gt, "41,31,24,32\n43,32,24,32\n");
  expect_clean_error(run_ilnet("track " + q(seq)), {gt.string() + ":", "has 2 boxes for 8 frames"});
  write_file(gt, "");
  expect_clean_error(run_ilnet("track " + q(seq)), {gt.string() + ":", "contains no boxes"});
}

TEST(Cli, BadInitialBoxes) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 4);
  expect_clean_error(run_ilnet("track " + q(seq) + " --init 10,10,0,20"), {"--init", "positive width and height"});
  expect_clean_error(run_ilnet("track " + q(seq) + " --init 10,10,-5,20"), {"--init", "positive width and height"});
  expect_clean_error(run_ilnet("track " + q(seq) + " --init 400,10,20,20"), {"--init", "outside the 160x120 frame"});
  expect_clean_error(run_ilnet("track " + q(seq) + " --init 1,2,3"), {"--init", "expected x,y,w,h"});
  // A bad box in the ground truth names the file and line.
  write_file(seq / "groundtruth_rect.txt", "500,500,10,10\n1,1,5,5\n1,1,5,5\n1,1,5,5\n");
  expect_clean_error(run_ilnet("track " + q(seq)), {(seq / "groundtruth_rect.txt").string() + ":1", "outside"});
  write_file(seq / "groundtruth_rect.txt", "5,5,0,0\n1,1,5,5\n1,1,5,5\n1,1,5,5\n");
  expect_clean_error(run_ilnet("track " + q(seq)), {(seq / "groundtruth_rect.txt").string() + ":1", "positive"});
}

TEST(Cli, EmptyFoldersVideosAndMissingInputs) {
  TempDir dir;
  fs::create_directories(dir / "empty");
  expect_clean_error(run_ilnet("track " + q(dir / "empty") + " --init 1,1,5,5"), {"empty", "contains no images"});
  write_file(dir / "broken.mp4", "not a video at all");
  expect_clean_error(run_ilnet("track " + q(dir / "broken.mp4") + " --init 1,1,5,5"),
                     {"broken.mp4", "cannot be opened as a video"});
  expect_clean_error(run_ilnet("track " + q(dir / "nothing_here")), {"nothing_here", "no such file or folder"});
  SyntheticScene scene;
  scene.write_video(dir / "clip.avi");
  expect_clean_error(run_ilnet("track " + q(dir / "clip.avi")), {"clip.avi", "--init"});
  expect_clean_error(run_ilnet("eval --dataset " + q(dir / "empty")), {"empty", "is no dataset layout ilnet knows"});
  expect_clean_error(run_ilnet("track --camera 63 --init 1,1,5,5"), {"camera 63", "cannot be opened"});
}

TEST(Cli, UnknownTrackerName) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 3);
  expect_clean_error(run_ilnet("track " + q(seq) + " --tracker foo"), {"unknown tracker 'foo'", "csrt"});
  expect_clean_error(run_ilnet("eval --dataset " + q(dir.path()) + " --trackers csrt,bar --out " + q(dir / "o")),
                     {"unknown tracker 'bar'"});
  EXPECT_FALSE(fs::exists(dir / "o"));  // names are checked before any work
}

TEST(Cli, ScoreReportsShortAndLongResults) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "data/S", 6);
  fs::create_directories(dir / "res");
  fs::copy_file(seq / "groundtruth_rect.txt", dir / "res" / "S.txt");
  auto r = run_ilnet("score --dataset " + q(dir / "data") + " --results " + q(dir / "res") + " --json " +
                     q(dir / "score.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("0.9524"), std::string::npos) << r.out;  // perfect: 20/21
  const auto j = nlohmann::json::parse(read_file(dir / "score.json"));
  EXPECT_NEAR(j.at("trackers").at("res").at("auc").get<double>(), 20.0 / 21.0, 1e-6);

  write_file(dir / "res" / "S.txt", "41,31,24,32\n41,31,24,32\n");
  r = run_ilnet("score --dataset " + q(dir / "data") + " --results " + q(dir / "res"));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("S.txt: result shorter than its ground truth (2 boxes"), std::string::npos) << r.err;
  expect_clean_error(run_ilnet("score --strict --dataset " + q(dir / "data") + " --results " + q(dir / "res")),
                     {"S.txt", "result shorter than its ground truth"});
  std::string longer;
  for (int i = 0; i < 7; ++i) longer += "41,31,24,32\n";
  write_file(dir / "res" / "S.txt", longer);
  expect_clean_error(run_ilnet("score --dataset " + q(dir / "data") + " --results " + q(dir / "res")),
                     {(dir / "res" / "S.txt").string(), "result longer than its ground truth: 7 boxes", "has 6"});
  fs::remove(dir / "res" / "S.txt");
  expect_clean_error(run_ilnet("score --dataset " + q(dir / "data") + " --results " + q(dir / "res")),
                     {"S.txt", "missing result file"});
}

TEST(Cli, ScoreSingleFiles) {
  TempDir dir;
  write_file(dir / "gt.txt", "1,1,10,10\n1,1,10,10\n");
  write_file(dir / "r.txt", "1,1,10,10\n6,1,10,10\n");
  const auto r = run_ilnet("score --groundtruth " + q(dir / "gt.txt") + " --results " + q(dir / "r.txt") +
                           " --json " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // By hand: frame 1 is the ground truth (overlap 1 passes 20 of the 21
  // thresholds); frame 2 is shifted by half its width, overlap 50/150 = 1/3,
  // which passes t = 0 .. 0.30 (7 thresholds). AUC = (20 + 7) / 42. Centre
  // errors 0 and 5 px pass 20 px: P@20 = 1.
  const auto j = nlohmann::json::parse(read_file(dir / "s.json"));
  EXPECT_NEAR(j.at("trackers").at("r").at("auc").get<double>(), 27.0 / 42.0, 1e-6);
  EXPECT_NEAR(j.at("trackers").at("r").at("precision20").get<double>(), 1.0, 1e-9);
  EXPECT_NE(r.out.find("r                 0.6429  1.0000"), std::string::npos) << r.out;
}

// --box-errors: the size and centre oracles per sequence, and the same
// one-line errors as the scores for results that cannot be read.
TEST(Cli, ScoreBoxErrors) {
  TempDir dir;
  write_file(dir / "gt.txt", "1,1,10,10\n1,1,10,10\n");
  write_file(dir / "r.txt", "1,1,10,10\n6,1,10,10\n");
  const auto r = run_ilnet("score --box-errors --groundtruth " + q(dir / "gt.txt") + " --results " + q(dir / "r.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // AUC 27/42 as above; with the truth's centre both frames are perfect
  // (20/21); frame 2 lies half a width right, frame 1 none: dx 0.25.
  EXPECT_NE(r.out.find("| r | 2 | 0.643 | 0.643 | 0.952 | 0.250 | 0.000 | 0.000 | 0.000 | 0.000 |"), std::string::npos)
      << r.out;
  write_file(dir / "r.txt", "1,1,10,10\n6,1,ten,10\n");
  expect_clean_error(run_ilnet("score --box-errors --groundtruth " + q(dir / "gt.txt") + " --results " +
                               q(dir / "r.txt")),
                     {"r.txt"});
}

TEST(Cli, EvalWritesResultsSummaryAndPlots) {
  TempDir dir;
  make_sequence(dir, "data/Alpha", 12);
  make_sequence(dir, "data/Beta", 10);
  write_file(dir / "data/Beta/otb_meta.json", R"({"attributes": "SV, OCC"})");
  // A published result folder joins the comparison.
  fs::create_directories(dir / "pub");
  fs::copy_file(dir / "data/Alpha/groundtruth_rect.txt", dir / "pub/Alpha.txt");
  fs::copy_file(dir / "data/Beta/groundtruth_rect.txt", dir / "pub/Beta.txt");
  const fs::path out = dir / "out";
  const auto r = run_ilnet("eval --dataset " + q(dir / "data") + " --trackers csrt,kcf --jobs 2 --seeds 2 --out " +
                           q(out) + " --external Oracle=" + q(dir / "pub"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"csrt/Alpha.txt", "csrt/Beta.txt", "kcf/Alpha.txt", "csrt/Alpha.stats.json", "summary.json",
                        "summary.md", "plots/success.png", "plots/precision.png", "plots/success_SV.png",
                        "plots/success_OCC.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "csrt/seed2"));  // deterministic trackers run once
  EXPECT_EQ(count_lines(out / "csrt/Alpha.txt"), 12u);
  const auto j = nlohmann::json::parse(read_file(out / "summary.json"));
  for (const char* t : {"csrt", "kcf", "Oracle"}) {
    const auto& e = j.at("trackers").at(t);
    for (const char* key : {"auc", "precision20", "auc_std", "fps", "sequences"}) EXPECT_TRUE(e.contains(key)) << t << key;
    EXPECT_EQ(e.at("sequences").at("Alpha").at("frames"), 12);
  }
  EXPECT_GT(j.at("trackers").at("csrt").at("fps").get<double>(), 0);
  EXPECT_TRUE(j.at("trackers").at("Oracle").at("fps").is_null());
  EXPECT_NEAR(j.at("trackers").at("Oracle").at("auc").get<double>(), 20.0 / 21.0, 1e-6);
  EXPECT_GT(j.at("trackers").at("csrt").at("auc").get<double>(), 0.5);
  EXPECT_NE(read_file(out / "summary.md").find("Oracle (published)"), std::string::npos);
}

TEST(Cli, EvalExternalFolderMissingASequence) {
  TempDir dir;
  make_sequence(dir, "data/Alpha", 5);
  fs::create_directories(dir / "pub");
  expect_clean_error(run_ilnet("eval --dataset " + q(dir / "data") + " --trackers kcf --out " + q(dir / "o") +
                               " --external P=" + q(dir / "pub")),
                     {(dir / "pub" / "Alpha.txt").string(), "missing result file"});
  EXPECT_FALSE(fs::exists(dir / "o/kcf/Alpha.txt"));  // checked before any tracking
  // A published result longer than its ground truth is found before tracking too.
  write_file(dir / "pub/Alpha.txt", "1,1,5,5\n1,1,5,5\n1,1,5,5\n1,1,5,5\n1,1,5,5\n1,1,5,5\n");
  expect_clean_error(run_ilnet("eval --dataset " + q(dir / "data") + " --trackers kcf --out " + q(dir / "o") +
                               " --external P=" + q(dir / "pub")),
                     {(dir / "pub" / "Alpha.txt").string(), "longer than its ground truth"});
  EXPECT_FALSE(fs::exists(dir / "o/kcf/Alpha.txt"));
  expect_clean_error(run_ilnet("eval --dataset " + q(dir / "data") + " --trackers kcf --external nodir"),
                     {"--external", "NAME=DIR"});
}

// The README's main job, shortened: the default tracker on vtest.avi.
TEST(Cli, DemoOnVtest) {
  if (!fs::exists("/usr/share/doc/opencv-doc/examples/data/vtest.avi")) GTEST_SKIP() << "opencv-doc is not installed";
  TempDir dir;
  const auto r = run_ilnet("demo --max-frames 30 --out-dir " + q(dir / "demo"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fps"), std::string::npos);
  const std::string stem = "vtest_" + default_tracker_name();
  EXPECT_EQ(count_lines(dir / "demo" / (stem + ".txt")), 30u);
  const auto stats = nlohmann::json::parse(read_file(dir / "demo" / (stem + ".stats.json")));
  EXPECT_EQ(stats.at("summary").at("frames"), 30);
  cv::VideoCapture video((dir / "demo" / (stem + ".mp4")).string());
  ASSERT_TRUE(video.isOpened());
  cv::Mat frame;
  ASSERT_TRUE(video.read(frame));
  EXPECT_EQ(frame.size(), cv::Size(768, 576));
}

// The issue's acceptance run on the shared OTB sequences (skipped without them).
TEST(Cli, EvalOnSharedOtbSequences) {
  ILNET_REQUIRE_SHARED();
  TempDir dir;
  const auto r = run_ilnet("eval --trackers csrt,kcf --jobs 2 --dataset " + q(shared_dir() / "data" / "otb") +
                           " --out " + q(dir / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  // CSRT follows these three sequences reasonably (AUC 0.53 measured); a broken
  // pipeline scores near 0.
  EXPECT_GT(j.at("trackers").at("csrt").at("auc").get<double>(), 0.4);
  EXPECT_EQ(j.at("trackers").at("csrt").at("sequences").size(), 3u);
}

TEST(Cli, ThreadsBelowOneAreRejected) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 5);
  for (const char* n : {"0", "-1", "1.5", "two", "0x2", "99999999999"}) {
    expect_clean_error(run_ilnet("track " + q(seq) + " --tracker kcf --threads " + n + " --out " + q(dir / "b.txt")),
                       {"--threads", "auto or a whole number at least 1", n});
    expect_clean_error(run_ilnet("eval --dataset " + q(dir.path()) + " --trackers kcf --threads " + n + " --out " +
                                 q(dir / "o")),
                       {"--threads", "auto or a whole number at least 1", n});
  }
  EXPECT_EQ(run_ilnet("track " + q(seq) + " --tracker kcf --threads auto --out " + q(dir / "b.txt")).exit_code, 0);
  expect_clean_error(run_ilnet("demo --threads 0 --out-dir " + q(dir / "demo")), {"--threads", "at least 1"});
}

TEST(Cli, ParamsAreCheckedBeforeAnyWork) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 5);
  expect_clean_error(run_ilnet("eval --dataset " + q(dir.path()) + " --trackers kcf --param fine_grid=3 --out " +
                               q(dir / "o")),
                     {"kcf: unknown parameter 'fine_grid' (it has none)"});
  EXPECT_FALSE(fs::exists(dir / "o"));
  expect_clean_error(run_ilnet("track " + q(seq) + " --param fine_grid --out " + q(dir / "b.txt")),
                     {"--param: expected NAME=VALUE, got 'fine_grid'"});
  expect_clean_error(run_ilnet("track " + q(seq) + " --param a=1 --param a=2 --out " + q(dir / "b.txt")),
                     {"--param: a is given twice"});
  expect_clean_error(run_ilnet("track " + q(seq) + " --param fine_grid=0 --out " + q(dir / "b.txt")),
                     {"ilnet: parameter fine_grid: expected a whole number from 1 to 100, got '0'"});
  const auto listed = run_ilnet("trackers --params");
  EXPECT_EQ(listed.exit_code, 0);
  EXPECT_NE(listed.out.find("keep_first_frame"), std::string::npos) << listed.out;
}

// ILNET's boxes and scores do not depend on the thread count (bitwise: the
// scores are written with all their digits and read back exactly; to
// thread_score_tolerance() where oneDNN's kernels are not thread-invariant).
TEST(Cli, IlnetTracksTheSameWithOneAndTwoThreads) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 8);
  std::vector<std::string> boxes;
  std::vector<std::vector<double>> scores;  // -1: none (the first frame)
  for (const char* n : {"1", "2"}) {
    const std::string out = (dir / (std::string("b") + n + ".txt")).string();
    const std::string stats = (dir / (std::string("s") + n + ".json")).string();
    const auto r = run_ilnet("track " + q(seq) + " --threads " + n + " --seed 5 --out " + q(out) + " --stats " + q(stats));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    boxes.push_back(read_file(out));
    const auto j = nlohmann::json::parse(read_file(stats));  // kept alive: the loop iterates into it
    scores.emplace_back();
    for (const auto& f : j.at("per_frame"))
      scores.back().push_back(f.at("score").is_null() ? -1.0 : f.at("score").get<double>());
  }
  EXPECT_EQ(boxes[0], boxes[1]);
  ASSERT_EQ(scores[0].size(), scores[1].size());
  for (std::size_t i = 0; i < scores[0].size(); ++i)
    EXPECT_NEAR(scores[0][i], scores[1][i], thread_score_tolerance()) << "frame " << i + 1;
  EXPECT_EQ(count_lines(dir / "b1.txt"), 8u);
}

// build/ilnet sets the OpenMP wait policy (unless the user chose one) and runs
// ilnet-core beside it with the same arguments and exit code: checked with a
// copy of the launcher next to a stand-in core that reports what it got.
TEST(Cli, LauncherSetsTheWaitPolicyAndRunsTheCore) {
  TempDir dir;
  fs::copy_file(ILNET_CLI, dir / "ilnet");
  write_file(dir / "ilnet-core", "#!/bin/sh\necho \"args=$*\"\necho \"spin=${GOMP_SPINCOUNT-unset} "
                                 "policy=${OMP_WAIT_POLICY-unset}\"\nexit 7\n");
  fs::permissions(dir / "ilnet-core", fs::perms::owner_all);
  auto run = [&](const std::string& env) {
    const std::string cmd = "env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY " + env + " " + q(dir / "ilnet") +
                            " track 'a b' --seed 3 > " + q(dir / "out.txt") + " 2>&1";
    const int status = std::system(cmd.c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(dir / "out.txt"));
  };
  auto [code, out] = run("");
  EXPECT_EQ(code, 7);
  EXPECT_NE(out.find("args=track a b --seed 3"), std::string::npos) << out;
  EXPECT_NE(out.find("spin=3000 policy=unset"), std::string::npos) << out;
  std::tie(code, out) = run("OMP_WAIT_POLICY=active");
  EXPECT_NE(out.find("spin=unset policy=active"), std::string::npos) << out;
  std::tie(code, out) = run("GOMP_SPINCOUNT=5");
  EXPECT_NE(out.find("spin=5 policy=unset"), std::string::npos) << out;
  fs::remove(dir / "ilnet-core");
  std::tie(code, out) = run("");
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("ilnet: error: cannot run " + (dir / "ilnet-core").string()), std::string::npos) << out;
}
