// Output files of the ilnet binary: devices and symlinks written through,
// write errors reported, outputs that would replace an input or each other
// refused, and no temporary file left behind.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "ilnet/data.hpp"
#include "test_util.hpp"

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
