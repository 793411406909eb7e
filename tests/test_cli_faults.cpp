// Faults that must not lose finished work, and bad inputs that must give one
// clear line: failing eval runs, signals, tracker and OpenCV errors, damaged
// frames and videos, duplicate names, names that would reach a shell.
#include <fcntl.h>
#include <filesystem>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "ilnet/data.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

extern char** environ;

using namespace ilnet;
using namespace ilnet::test;

namespace {

// Starts `ilnet ARGS...` with stdout/stderr to files, waits until `file` has
// at least `lines` lines, sends `sig`, and returns the exit code.
int interrupt_when(const std::vector<std::string>& args, const fs::path& file, std::size_t lines, int sig,
                   const fs::path& log) {
  std::vector<std::string> argv_s = {ILNET_CLI};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, ILNET_CLI, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_lines(file) < lines && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

TEST(CliFaults, EvalRecordsAFailedRunAndFinishesTheOthers) {
  TempDir dir;
  make_sequence(dir, "data/Alpha", 8);
  const fs::path beta = make_sequence(dir, "data/Beta", 8);
  make_sequence(dir, "data/Gamma", 8);
  write_file(beta / "img/0005.jpg", "not an image");
  const fs::path out = dir / "out";
  const auto r = run_ilnet("eval -d " + q(dir / "data") + " --trackers csrt,kcf --out " + q(out));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("failed: " + (beta / "img/0005.jpg").string()), std::string::npos) << r.err;
  for (const char* f : {"csrt/Alpha.txt", "csrt/Gamma.txt", "kcf/Alpha.txt", "kcf/Gamma.txt", "summary.json",
                        "summary.md", "plots/success.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(count_lines(out / "kcf/Gamma.txt"), 8u);  // queued after the failure, still run
  EXPECT_EQ(count_lines(out / "csrt/Beta.txt"), 4u);  // the frames before the bad one
  const auto j = nlohmann::json::parse(read_file(out / "summary.json"));
  ASSERT_EQ(j.at("failed_runs").size(), 2u);
  EXPECT_EQ(j.at("failed_runs")[0].at("tracker"), "csrt");
  EXPECT_EQ(j.at("failed_runs")[0].at("sequence"), "Beta");
  EXPECT_NE(j.at("failed_runs")[0].at("error").get<std::string>().find("0005.jpg"), std::string::npos);
  // Beta's 4 missing frames count as failures, so it scores below the others.
  const auto& seqs = j.at("trackers").at("kcf").at("sequences");
  EXPECT_LT(seqs.at("Beta").at("auc").get<double>(), seqs.at("Alpha").at("auc").get<double>());
  EXPECT_NE(read_file(out / "summary.md").find("2 run(s) failed"), std::string::npos);
}

TEST(CliFaults, SignalsKeepBoxesStatsAndAPlayableVideo) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 400;
  scene.dx = 0.2;
  scene.dy = 0.1;
  scene.write_otb(dir / "data/S");
  for (const auto& [sig, code, name] : {std::tuple{SIGINT, 130, "SIGINT"}, std::tuple{SIGTERM, 143, "SIGTERM"}}) {
    const fs::path boxes = dir / (std::string(name) + ".txt"), stats = dir / (std::string(name) + ".json"),
                   video = dir / (std::string(name) + ".mp4");
    const int exit_code = interrupt_when({"track", (dir / "data/S").string(), "-t", "csrt", "-o", boxes.string(), "--stats",
                                          stats.string(), "--video-out", video.string(), "--no-progress"},
                                         boxes, 20, sig, dir / "log.txt");
    EXPECT_EQ(exit_code, code) << read_file(dir / "log.txt");
    EXPECT_NE(read_file(dir / "log.txt").find("interrupted by " + std::string(name)), std::string::npos)
        << read_file(dir / "log.txt");
    const std::size_t n = count_lines(boxes);
    EXPECT_GE(n, 20u);
    EXPECT_LT(n, 400u) << "the run was not stopped";
    const auto j = nlohmann::json::parse(read_file(stats));
    EXPECT_EQ(j.at("interrupted"), name);
    EXPECT_EQ(j.at("summary").at("frames").get<std::size_t>(), n);
    cv::VideoCapture back(video.string());
    ASSERT_TRUE(back.isOpened()) << "the video was not finalised";
    EXPECT_EQ(std::size_t(back.get(cv::CAP_PROP_FRAME_COUNT)), n);
  }
  // eval: the run in progress keeps its boxes and stats as .part files (not
  // a finished run: --resume redoes it), and no summary is written.
  const int exit_code = interrupt_when({"eval", "-d", (dir / "data").string(), "--trackers", "csrt", "--out",
                                        (dir / "out").string()},
                                       dir / "out/csrt/S.txt.part", 20, SIGINT, dir / "log.txt");
  EXPECT_EQ(exit_code, 130) << read_file(dir / "log.txt");
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "out/csrt/S.stats.json.part")).at("interrupted"), "SIGINT");
  EXPECT_GE(count_lines(dir / "out/csrt/S.txt.part"), 20u);
  EXPECT_FALSE(fs::exists(dir / "out/csrt/S.txt"));
  EXPECT_FALSE(fs::exists(dir / "out/csrt/S.stats.json"));
  EXPECT_FALSE(fs::exists(dir / "out/summary.json"));
  EXPECT_NE(read_file(dir / "log.txt").find("--resume goes on"), std::string::npos) << read_file(dir / "log.txt");
}

TEST(CliFaults, TrackerErrorsAreOneLineWithTheStatsWritten) {
  TempDir dir;
  SyntheticScene scene;
  scene.width = 640;
  scene.height = 360;
  scene.frames = 3;
  scene.write_otb(dir / "S");
  // OpenCV's CSRT asserts on these legal boxes; the user gets a sentence.
  for (const char* box : {"1,1,1,1", "639,1,2,359"}) {
    const auto r = run_ilnet("track " + q(dir / "S") + " -t csrt --init " + box + " -o " + q(dir / "b.txt") +
                             " --stats " + q(dir / "s.json"));
    expect_clean_error(r, {"--init", "csrt cannot start on box " + std::string(box)});
    const auto j = nlohmann::json::parse(read_file(dir / "s.json"));
    EXPECT_NE(j.at("error").get<std::string>().find("cannot start"), std::string::npos);
  }
  // Boxes far larger than the frame are refused at once, not after gigabytes.
  for (const char* box : {"1,1,8000,8000", "1,1,1e6,1e6"})
    expect_clean_error(run_ilnet("track " + q(dir / "S") + " --init " + box), {"--init", "larger than the 640x360 frame"});
}

TEST(CliFaults, DamagedJpegIsNamedAndCounted) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 6);
  const fs::path cut = seq / "img/0003.jpg";
  const std::string bytes = read_file(cut);
  std::ofstream(cut, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ilnet: warning: " + cut.string() + ": JPEG is cut short"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "s.json"));
  EXPECT_EQ(j.at("summary").at("damaged_frames"), nlohmann::json::array({3}));
}

TEST(CliFaults, TruncatedVideoSaysHowManyFramesItLost) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 40;
  scene.write_video(dir / "clip.avi");
  // Cut the file: the header still declares 40 frames.
  const std::string bytes = read_file(dir / "clip.avi");
  std::ofstream(dir / "cut.avi", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto r = run_ilnet("track " + q(dir / "cut.avi") + " -t kcf --init 41,31,24,32 -o " + q(dir / "b.txt") +
                           " --stats " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t n = count_lines(dir / "b.txt");
  EXPECT_LT(n, 40u);
  EXPECT_NE(r.err.find("announced 40 frames, " + std::to_string(n) + " could be decoded"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "s.json")).at("summary").at("frames_declared"), 40);
}

TEST(CliFaults, DuplicateNamesAreRefused) {
  TempDir dir;
  make_sequence(dir, "data/Alpha", 4);
  fs::create_directories(dir / "pub");
  fs::copy_file(dir / "data/Alpha/groundtruth_rect.txt", dir / "pub/Alpha.txt");
  const std::string eval = "eval -d " + q(dir / "data") + " --out " + q(dir / "o");
  expect_clean_error(run_ilnet(eval + " --trackers kcf --external kcf=" + q(dir / "pub")), {"--external kcf", "taken"});
  expect_clean_error(run_ilnet(eval + " --trackers csrt,csrt"), {"--trackers", "'csrt' is named twice"});
  expect_clean_error(run_ilnet(eval + " --trackers kcf --sequences Alpha,Alpha"), {"--sequences", "'Alpha' is named twice"});
  expect_clean_error(run_ilnet(eval + " --trackers kcf --sequences Alpha,,Alpha"), {"--sequences", "empty name"});
  expect_clean_error(run_ilnet(eval + " --trackers kcf --external P=" + q(dir / "pub") + " --external P=" + q(dir / "pub")),
                     {"--external P", "taken"});
  EXPECT_FALSE(fs::exists(dir / "o"));
  expect_clean_error(run_ilnet("score -d " + q(dir / "data") + " -r A=" + q(dir / "pub") + " -r A=" + q(dir / "pub")),
                     {"--results", "'A' is given twice"});
}

// A dataset or a results archive must not be able to run commands through
// the plots' gnuplot scripts: attribute names, result folder names and -r
// names carry a newline followed by gnuplot's shell escape.
TEST(CliFaults, NamesFromOutsideNeverReachAShell) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "data/Alpha", 5);
  const fs::path res = dir / "res\n!touch PWNED_FOLDER\n";
  fs::create_directories(res);
  fs::copy_file(seq / "groundtruth_rect.txt", res / "Alpha.txt");
  const std::string cd = "cd " + q(dir.path()) + " && ";
  auto r = run_ilnet("score -d " + q(dir / "data") + " -r " + q(res) + " -r \"$(printf 'x\\n!touch PWNED_NAME\\ny')\"=" + q(res) +
                         " --plots " + q(dir / "plots"),
                     cd);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "plots/success.png"));
  write_file(seq / "otb_meta.json", "{\"attributes\": \"SV, X\\n!touch PWNED_ATTR\\nY\"}");
  r = run_ilnet("score -d " + q(dir / "data") + " -r R=" + q(res) + " --plots " + q(dir / "plots2"), cd);
  // Refusing the name is as good as escaping it; running it is not.
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  write_file(seq / "otb_meta.json", "{\"attributes\": \"SV, ../../ESCAPED\"}");
  r = run_ilnet("score -d " + q(dir / "data") + " -r R=" + q(res) + " --plots " + q(dir / "plots3"), cd);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  // A payload that ran would have created its marker file in gnuplot's working folder.
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name != "PWNED_FOLDER" && name != "PWNED_NAME" && name != "PWNED_ATTR") << e.path();
  }
  EXPECT_FALSE(fs::exists(dir / "ESCAPED.png"));
  EXPECT_FALSE(fs::exists(dir.path().parent_path() / "ESCAPED.png"));
}

TEST(CliFaults, PathsThatAreNotUtf8StillGiveStatsAndSummaries) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "data/f_lat\xe9", 4);
  auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(nlohmann::json::parse(read_file(dir / "s.json")).at("input").get<std::string>().find("f_lat\xef\xbf\xbd"),
            std::string::npos);
  r = run_ilnet("eval -d " + q(dir / "data") + " --trackers kcf --out " + q(dir / "o"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NO_THROW(nlohmann::json::parse(read_file(dir / "o/summary.json")));
  EXPECT_TRUE(fs::exists(dir / "o/plots/success.png"));
}

TEST(CliFaults, StaleSeedFoldersOfAnEarlierEvalAreRemoved) {
  TempDir dir;
  make_sequence(dir, "data/Alpha", 4);
  write_file(dir / "o/kcf/seed3/Alpha.txt", "1,1,1,1\n");
  write_file(dir / "o/kcf/seedling/keep.txt", "not ours\n");
  const auto r = run_ilnet("eval -d " + q(dir / "data") + " --trackers kcf --out " + q(dir / "o"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o/kcf/seed3"));
  EXPECT_TRUE(fs::exists(dir / "o/kcf/seedling/keep.txt"));
}

TEST(CliFaults, CommandLineValuesAreCheckedPlainly) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 2);
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {"track " + q(seq) + " --max-frames -1", "--max-frames: '-1' is not a whole number >= 0"},
           {"track " + q(seq) + " --seed -1", "--seed: '-1' is not a whole number >= 0"},
           {"track --camera -1 --init 1,1,5,5", "--camera: '-1' is not a whole number >= 0"},
           {"eval -d " + q(dir.path()) + " --jobs 0", "--jobs: '0' is not a whole number >= 1"},
           {"eval -d " + q(dir.path()) + " --seeds 1.5", "--seeds: '1.5' is not a whole number >= 1"}}) {
    const auto r = run_ilnet(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err.rfind("ilnet: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // The whole 64-bit range of seeds is usable.
  EXPECT_EQ(run_ilnet("track " + q(seq) + " -t kcf -o /dev/null --seed 18446744073709551615").exit_code, 0);
  const auto r = run_ilnet("bogus");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("unknown command 'bogus'"), std::string::npos) << r.err;
  expect_clean_error(run_ilnet("track " + q(seq) + " -t mdnet --backbone-model " + q(dir.path())),
                     {dir.path().string(), "is a folder"});
}

TEST(CliFaults, OneFrameHasNoFrameRate) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 1);
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fps n/a"), std::string::npos) << r.out;
  EXPECT_TRUE(nlohmann::json::parse(read_file(dir / "s.json")).at("summary").at("fps").is_null());
}

TEST(CliFaults, DemoNamesItsOutputsAfterTheVideo) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 4;
  scene.write_video(dir / "other.avi");
  const auto r = run_ilnet("demo --video " + q(dir / "other.avi") + " --init 41,31,24,32 -t kcf --out-dir " +
                           q(dir / "d"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "d/other_kcf.txt"));
  EXPECT_TRUE(fs::exists(dir / "d/other_kcf.stats.json"));
  EXPECT_FALSE(fs::exists(dir / "d/vtest_kcf.txt"));
}
