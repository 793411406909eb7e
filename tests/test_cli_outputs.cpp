// Output files of the ilnet binary: devices and symlinks written through,
// write errors reported, outputs that would replace an input or each other
// refused, and no temporary file left behind.
#include <fcntl.h>
#include <filesystem>
#include <sys/file.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "ilnet/data.hpp"
#include "model_util.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

bool is_char_device(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

std::vector<std::string> leftover_temp_files(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") found.push_back(e.path().string());
  return found;
}

// The shell lets a process write at most `blocks` x 512 bytes per file, and
// ignores SIGXFSZ, so writes past that fail with EFBIG as on a full disk.
std::string file_size_limit(int blocks) { return "ulimit -f " + std::to_string(blocks) + "; trap '' XFSZ; "; }

}  // namespace

TEST(CliOutputs, DeviceNodesAreWrittenThroughNotReplaced) {
  if (!is_char_device("/dev/full") || !is_char_device("/dev/null")) GTEST_SKIP() << "no /dev/full or /dev/null";
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 4);
  // A full device is a write error, reported, and the node stays a node.
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o /dev/null --stats /dev/full"),
                     {"/dev/full", "No space left on device"});
  EXPECT_TRUE(is_char_device("/dev/full"));
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o /dev/full"), {"/dev/full", "No space left on device"});
  EXPECT_TRUE(is_char_device("/dev/full"));
  auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats /dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(is_char_device("/dev/null"));
  // Stats on standard output through /dev/stdout: written there, nothing replaced.
  r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats /dev/stdout");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"per_frame\""), std::string::npos) << r.out;
  EXPECT_TRUE(leftover_temp_files(dir.path()).empty());
}

TEST(CliOutputs, SymlinkKeepsItsLinkAndItsTargetIsReplaced) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 4);
  write_file(dir / "real/stats.json", "old");
  fs::create_symlink(dir / "real/stats.json", dir / "link.json");
  fs::create_symlink(dir / "real/new.json", dir / "dangling.json");
  auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "link.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_NO_THROW(nlohmann::json::parse(read_file(dir / "real/stats.json")));
  r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "dangling.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.json"));
  EXPECT_NO_THROW(nlohmann::json::parse(read_file(dir / "real/new.json")));
  // The boxes file through a symlink too.
  fs::create_symlink(dir / "real/boxes.txt", dir / "boxes_link.txt");
  r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "boxes_link.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "boxes_link.txt"));
  EXPECT_EQ(count_lines(dir / "real/boxes.txt"), 4u);
}

TEST(CliOutputs, WriteErrorsAreReportedAndLeaveNoTemporaryFile) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 6);
  // The stats of 6 frames exceed 512 bytes; the boxes do not.
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "out/b.txt") + " --stats " +
                               q(dir / "out/s.json"),
                           file_size_limit(1));
  expect_clean_error(r, {(dir / "out/s.json").string(), "write failed", "too large"});
  EXPECT_EQ(count_lines(dir / "out/b.txt"), 6u);  // what was tracked is kept
  EXPECT_FALSE(fs::exists(dir / "out/s.json"));
  EXPECT_TRUE(leftover_temp_files(dir.path()).empty()) << leftover_temp_files(dir.path()).front();
}

TEST(CliOutputs, ReplacingKeepsTheFilesPermissionsAndWorksAtNameMax) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 3);
  const std::string name(255 - 5, 'n');  // a legal 255-byte name: "<250 x n>.json"
  const fs::path stats = dir / (name + ".json");
  auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(stats));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NO_THROW(nlohmann::json::parse(read_file(stats)));
  fs::permissions(stats, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(stats));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::status(stats).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

TEST(CliOutputs, OutputsThatAreInputsOrEachOtherAreRefusedBeforeAnyWork) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 4);
  const fs::path gt = seq / "groundtruth_rect.txt";
  const std::string gt_text = read_file(gt);
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(gt)), {gt.string(), "--out", "input"});
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "r.txt") + " --stats " + q(seq / "s.json")),
                     {"--stats", "lies inside an input"});
  EXPECT_EQ(read_file(gt), gt_text);
  // The same file named twice, also through another spelling of its path.
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "x.txt") + " --stats " + q(dir / "./x.txt")),
                     {"x.txt", "given as both --out and --stats"});
  EXPECT_FALSE(fs::exists(dir / "x.txt"));
  // A folder where a file is wanted fails before tracking, with nothing written.
  fs::create_directories(dir / "folder");
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "folder")),
                     {"folder", "is a folder"});
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_FALSE(fs::exists(dir / "folder.tmp"));
  // The video output onto the input video.
  SyntheticScene scene;
  scene.frames = 6;
  scene.write_video(dir / "clip.avi");
  const auto size = fs::file_size(dir / "clip.avi");
  expect_clean_error(run_ilnet("track " + q(dir / "clip.avi") + " -t kcf --init 41,31,24,32 -o " + q(dir / "c.txt") +
                               " --video-out " + q(dir / "clip.avi")),
                     {"clip.avi", "--video-out", "input"});
  EXPECT_EQ(fs::file_size(dir / "clip.avi"), size);
  // score: the report onto the ground truth, plots into a sequence.
  fs::create_directories(dir / "res");
  fs::copy_file(gt, dir / "res/S.txt");
  expect_clean_error(run_ilnet("score -d " + q(dir / "S/..") + " -r " + q(dir / "res") + " --json " + q(gt)),
                     {gt.string(), "--json"});
  EXPECT_EQ(read_file(gt), gt_text);
  expect_clean_error(run_ilnet("score -d " + q(dir.path()) + " -r " + q(dir / "res") + " --plots " + q(seq / "img")),
                     {"--plots", "lies inside an input"});
  EXPECT_FALSE(fs::exists(seq / "img/success.png"));
  // eval: its output folder inside the dataset.
  expect_clean_error(run_ilnet("eval -d " + q(dir.path()) + " --trackers kcf --out " + q(seq / "eval")),
                     {"--out", "lies inside an input"});
  EXPECT_FALSE(fs::exists(seq / "eval"));
}

TEST(CliOutputs, DashIsStandardOutput) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 5);
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o -", "cd " + q(dir.path()) + " && ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;
  EXPECT_FALSE(fs::exists(dir / "-"));
}

TEST(CliOutputs, ASecondWriterOfTheSameBoxFileIsRefused) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 4);
  write_file(dir / "b.txt", "1,2,3,4\n");
  // Another process (here: this test) is writing b.txt and holds its lock.
  const int fd = ::open((dir / "b.txt").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt")),
                     {"b.txt", "being written by another process"});
  // Nor may an atomically replaced output (--stats) take its place.
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o /dev/null --stats " + q(dir / "b.txt")),
                     {"b.txt", "being written by another process"});
  EXPECT_EQ(read_file(dir / "b.txt"), "1,2,3,4\n");  // its lines are untouched
  ::close(fd);
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines(dir / "b.txt"), 4u);
}

TEST(CliOutputs, VideoWriteErrorsAreReported) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 30;
  const fs::path seq = dir / "S";
  scene.write_otb(seq);
  // Unknown format: refused before tracking, nothing written.
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --video-out " + q(dir / "v.xyz")),
                     {"v.xyz", "unknown video format"});
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  // A full disk (here: a 4 KiB file size limit) while writing the video.
  for (const char* name : {"v.mp4", "v.avi"}) {
    const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --stats " + q(dir / "s.json") +
                                 " --video-out " + q(dir / name),
                             file_size_limit(8));
    expect_clean_error(r, {name, "video was not written completely"});
    EXPECT_EQ(count_lines(dir / "b.txt"), 30u);
    EXPECT_NE(nlohmann::json::parse(read_file(dir / "s.json")).at("error").get<std::string>().find(name),
              std::string::npos);
  }
}

TEST(CliOutputs, HardLinksAndOutputFoldersHoldingInputsAreRefused) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "data/S", 4);
  const fs::path gt = seq / "groundtruth_rect.txt";
  const std::string gt_text = read_file(gt);
  fs::create_hard_link(gt, dir / "hl.txt");
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "hl.txt")), {"hl.txt", "overwrite an input"});
  EXPECT_EQ(read_file(gt), gt_text);
  // eval's output folder must not hold the dataset or published results it reads.
  fs::create_directories(dir / "E");
  fs::rename(dir / "data", dir / "E/kcf");
  write_file(dir / "E/kcf/seed2/S/keep.txt", "mine\n");
  expect_clean_error(run_ilnet("eval -d " + q(dir / "E/kcf") + " --trackers kcf --seeds 1 --out " + q(dir / "E")),
                     {"--out would overwrite an input (--dataset)"});
  EXPECT_TRUE(fs::exists(dir / "E/kcf/seed2/S/keep.txt"));
  EXPECT_FALSE(fs::exists(dir / "E/kcf/S.txt"));
  // Published results in what would be the tracker's own result folder.
  fs::create_directories(dir / "F/kcf");
  fs::copy_file(dir / "E/kcf/S/groundtruth_rect.txt", dir / "F/kcf/S.txt");
  expect_clean_error(run_ilnet("eval -d " + q(dir / "E/kcf") + " --trackers kcf --out " + q(dir / "F") +
                               " --external P=" + q(dir / "F/kcf")),
                     {"--out would overwrite an input (--external P)"});
  EXPECT_EQ(read_file(dir / "F/kcf/S.txt"), gt_text);
  fs::create_directories(dir / "pub");
  fs::copy_file(dir / "E/kcf/S/groundtruth_rect.txt", dir / "pub/S.txt");
  // A file output inside a folder output would be overwritten by it.
  expect_clean_error(run_ilnet("score -d " + q(dir / "E/kcf") + " -r " + q(dir / "pub") + " --plots " + q(dir / "pl") +
                               " --json " + q(dir / "pl/success.dat")),
                     {"overlap"});
}

TEST(CliOutputs, StdoutAliasesWriteThroughTheDescriptor) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 3);
  // Into a pipe, and appended to a log file, without replacing it.
  const std::string cmd = std::string("'") + ILNET_CLI + "' track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") +
                          " --stats /dev/stdout | cat > " + q(dir / "piped.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(read_file(dir / "piped.json").find("\"per_frame\""), std::string::npos);
  write_file(dir / "log.txt", "PREVIOUS\n");
  const std::string append = std::string("'") + ILNET_CLI + "' track " + q(seq) + " -t kcf -o /dev/null --stats " +
                             "/dev/stdout >> " + q(dir / "log.txt");
  ASSERT_EQ(std::system(append.c_str()), 0);
  const std::string log = read_file(dir / "log.txt");
  EXPECT_EQ(log.rfind("PREVIOUS\n", 0), 0u) << log;
  EXPECT_NE(log.find("\"per_frame\""), std::string::npos);
  // Boxes on /dev/stdout are standard output: the report goes to stderr.
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o /dev/stdout");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
  // A full standard output is an error, not exit 0.
  const std::string full = std::string("'") + ILNET_CLI + "' track " + q(seq) + " -t kcf -o " + q(dir / "c.txt") +
                           " >/dev/full 2>" + q(dir / "err.txt");
  EXPECT_EQ(WEXITSTATUS(std::system(full.c_str())), 1);
  EXPECT_NE(read_file(dir / "err.txt").find("standard output: write failed"), std::string::npos);
}

TEST(CliOutputs, ARefusedRunLeavesTheEarlierResultsAndBadPathsFailFirst) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 5);
  ASSERT_EQ(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "keep.txt")).exit_code, 0);
  const std::string kept = read_file(dir / "keep.txt");
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "keep.txt") + " --init 1,1,1e6,1e6"),
                     {"larger than"});
  expect_clean_error(run_ilnet("track " + q(seq) + " -t csrt -o " + q(dir / "keep.txt") + " --init 1,1,1,1"),
                     {"cannot start"});
  EXPECT_EQ(read_file(dir / "keep.txt"), kept);
  // A stats path under a file, or ending in '/', fails before any tracking.
  write_file(dir / "afile", "x");
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "new.txt") + " --stats " + q(dir / "afile/s.json")),
                     {"afile/s.json", "not a folder"});
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "new.txt") + " --stats " + q(dir / "sub") + "/"),
                     {"needs a file name"});
  EXPECT_FALSE(fs::exists(dir / "new.txt"));
}

TEST(CliOutputs, IncompletePlotsAndOddFolderNames) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "data/S", 5);
  fs::create_directories(dir / "res");
  fs::copy_file(seq / "groundtruth_rect.txt", dir / "res/S.txt");
  const std::string cd = "cd " + q(dir.path()) + " && ";
  // A folder named like an option still gets its figures.
  auto r = run_ilnet("score -d data -r res --plots -pl", cd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "-pl/success.png"));
  // A PNG cut by a full disk (here a 8 KiB file size limit) is an error and removed.
  r = run_ilnet("score -d data -r res --plots cut", cd + file_size_limit(16));
  expect_clean_error(r, {".png", "did not write the complete figure"});
  for (const auto& e : fs::directory_iterator(dir / "cut"))
    if (e.path().extension() == ".png") {
      EXPECT_GT(fs::file_size(e.path()), 100u) << e.path();
    }
}

TEST(CliOutputs, SmallVideoOnAFullDiskIsCaught) {
  TempDir dir;
  const fs::path seq = make_sequence(dir, "S", 10);
  // Ten frames: the container's header may still claim them all.
  const auto r = run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "b.txt") + " --video-out " + q(dir / "v.AVI"),
                           file_size_limit(4));
  expect_clean_error(r, {"v.AVI", "video was not written completely"});
  EXPECT_FALSE(fs::exists(dir / "v.AVI"));
  EXPECT_TRUE(leftover_temp_files(dir.path()).empty());
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_NE(e.path().filename().string().rfind(".ilnet-", 0), 0u) << e.path();
}

// --score-maps: ILNET's coarse and fine maps of the chosen frames as images;
// bad frame lists and an unwritable folder fail with the option or file named.
TEST(CliOutputs, ScoreMapsOfChosenFrames) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 6;
  const fs::path seq = dir / "S";
  scene.write_otb(seq);
  const auto r = run_ilnet("track " + q(seq) + " --no-progress -o " + q(dir / "b.txt") + " --score-maps " +
                           q(dir / "maps") + " --score-map-frames 1,3-4,9");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "maps")) names.insert(e.path().filename().string());
  // Frame 1 is the given box (no candidates); frame 9 is past the end.
  EXPECT_EQ(names, (std::set<std::string>{"frame_000003_coarse.png", "frame_000003_fine.png", "frame_000004_coarse.png",
                                          "frame_000004_fine.png"}));
  const cv::Mat image = cv::imread((dir / "maps" / "frame_000003_coarse.png").string());
  EXPECT_EQ(image.size(), cv::Size(scene.width, scene.height));
  for (const char* bad : {"0", "4-3", "x", "2,", "-5", "3-"})
    expect_clean_error(run_ilnet("track " + q(seq) + " -o " + q(dir / "c.txt") + " --score-maps " + q(dir / "m2") +
                                 " --score-map-frames " + q(bad)),
                       {"--score-map-frames", bad});
  expect_clean_error(run_ilnet("track " + q(seq) + " -o " + q(dir / "c.txt") + " --score-map-frames 2"),
                     {"--score-map-frames needs --score-maps"});
  write_file(dir / "taken", "a file");
  expect_clean_error(run_ilnet("track " + q(seq) + " -o " + q(dir / "c.txt") + " --score-maps " + q(dir / "taken")),
                     {"taken"});
}

// --size-profile: a CSV of the object head's margins over 13 sizes at each
// frame's ground truth (frames 2..N); refused with a one-line error where
// there is no ground truth or no object head, before any output is written.
TEST(CliOutputs, SizeProfileAtTheGroundTruth) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 4;
  const fs::path seq = dir / "S";
  scene.write_otb(seq);
  const auto r = run_ilnet("track " + q(seq) + " --no-progress --param init_phases=1 -o " + q(dir / "b.txt") +
                           " --size-profile " + q(dir / "sizes.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream csv(read_file(dir / "sizes.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line,
            "frame,0.7462,0.7835,0.8227,0.8638,0.9070,0.9524,1.0000,1.0500,1.1025,1.1576,1.2155,1.2763,1.3401");
  for (int frame = 2; frame <= scene.frames; ++frame) {
    ASSERT_TRUE(std::getline(csv, line)) << "no line for frame " << frame;
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(frame));
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 13) << line;
  }
  EXPECT_FALSE(std::getline(csv, line)) << "an extra line: " << line;
  const std::string init = " --init " + format_file_box(scene.box(0));
  expect_clean_error(run_ilnet("track " + q(seq / "img") + init + " -o " + q(dir / "c.txt") + " --size-profile " +
                               q(dir / "none.csv")),
                     {"--size-profile needs ground truth"});
  expect_clean_error(run_ilnet("track " + q(seq) + " -t kcf -o " + q(dir / "c.txt") + " --size-profile " +
                               q(dir / "kcf.csv")),
                     {"--size-profile", "kcf has no object head"});
  expect_clean_error(run_ilnet("track " + q(seq) + " -o " + q(dir / "c.txt") + " --size-profile -"),
                     {"--size-profile needs a file name"});
  EXPECT_FALSE(fs::exists(dir / "none.csv"));
  EXPECT_FALSE(fs::exists(dir / "kcf.csv"));
  expect_clean_error(run_ilnet("track " + q(seq) + " -o " + q(dir / "d.txt") + " --size-profile " + q(dir / "d.txt")),
                     {"d.txt"});
}
