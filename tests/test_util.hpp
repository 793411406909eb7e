#pragma once
// Helpers shared by the tests: temporary folders, synthetic sequences, the
// optional ../shared data and running the ilnet binary.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ilnet/box.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"

namespace ilnet::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("ilnet_") + (info ? std::string(info->test_suite_name()) + "_" + info->name() : "x");
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / (name + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

// How far a CNN tracker's scores may differ between thread counts: not at
// all on AVX-512 CPUs, where oneDNN's kernels split the reductions of these
// shapes the same way for any team (so it has been on every one here); 1e-6
// elsewhere, as its AVX2 kernels do not (the scores differ by about 1e-8).
inline double thread_score_tolerance() { return __builtin_cpu_supports("avx512f") ? 0.0 : 1e-6; }

inline void write_file(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

inline std::string read_file(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::size_t count_lines(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// Frames of a textured object moving over a textured background, seeded.
// Boxes are 0-based image coordinates.
struct SyntheticScene {
  int width = 160, height = 120, frames = 20;
  Box start{40, 30, 24, 32};
  double dx = 2.0, dy = 1.0;
  unsigned seed = 7;

  Box box(int i) const { return {start.x + dx * i, start.y + dy * i, start.w, start.h}; }

  cv::Mat frame(int i) const {
    cv::Mat background(height, width, CV_8UC3);
    cv::RNG rng(seed);
    rng.fill(background, cv::RNG::UNIFORM, 60, 140);
    cv::GaussianBlur(background, background, {5, 5}, 1.5);
    cv::Mat object(int(start.h), int(start.w), CV_8UC3);
    cv::RNG orng(seed + 1);
    orng.fill(object, cv::RNG::UNIFORM, 0, 255);
    cv::rectangle(object, {2, 2, object.cols - 4, object.rows - 4}, cv::Scalar(250, 30, 30), 2);
    const Box b = box(i);
    object.copyTo(background(cv::Rect(int(b.x), int(b.y), object.cols, object.rows)));
    return background;
  }

  // Writes an OTB sequence: img/NNNN.ext and groundtruth_rect.txt (1-based).
  void write_otb(const fs::path& dir, int digits = 4, const std::string& ext = ".jpg", const std::string& sep = ",",
                 int first_number = 1) const {
    fs::create_directories(dir / "img");
    std::ofstream gt(dir / "groundtruth_rect.txt");
    for (int i = 0; i < frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%0*d", digits, first_number + i);
      cv::imwrite((dir / "img" / (std::string(name) + ext)).string(), frame(i));
      const Box b = to_otb(box(i));
      gt << b.x << sep << b.y << sep << b.w << sep << b.h << "\n";
    }
  }

  void write_video(const fs::path& file) const {
    cv::VideoWriter writer(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {width, height});
    for (int i = 0; i < frames; ++i) writer.write(frame(i));
  }
};

// The evaluation the eval tests run: "jitter" (randomised, registered in
// test_evaluate.cpp) with `seeds` seeds from `first_seed`, and KCF.
inline EvalOptions jitter_and_kcf(const fs::path& data, const fs::path& out, int seeds, std::uint64_t first_seed = 0) {
  EvalOptions o;
  o.dataset = data;
  o.trackers = {"jitter", "kcf"};
  o.out = out;
  o.seeds = seeds;
  o.first_seed = first_seed;
  return o;
}

// ../shared next to the checkout, or empty when absent.
inline fs::path shared_dir() {
  const fs::path p = fs::path(ILNET_SOURCE_DIR) / ".." / "shared";
  std::error_code ec;
  return fs::is_directory(p / "data", ec) ? p : fs::path();
}

#define ILNET_REQUIRE_SHARED()                                        \
  do {                                                                \
    if (::ilnet::test::shared_dir().empty()) GTEST_SKIP() << "../shared is absent"; \
  } while (0)

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `ilnet ARGS` (ARGS is shell-quoted by the caller) and captures output.
// `shell_prefix` runs first in the same shell (e.g. "cd DIR && ", "ulimit -f 4; ").
inline CommandResult run_ilnet(const std::string& args, const std::string& shell_prefix = "") {
  static int counter = 0;
  const fs::path base = fs::temp_directory_path() / ("ilnet_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string cmd = shell_prefix + "'" + ILNET_CLI + "' " + args + " >'" + base.string() + ".out' 2>'" +
                          base.string() + ".err' </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.out = read_file(base.string() + ".out");
  r.err = read_file(base.string() + ".err");
  fs::remove(base.string() + ".out");
  fs::remove(base.string() + ".err");
  return r;
}

// The message of the ilnet::Error that f() throws, or "" when it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// The command failed with exit code 1, and its stderr ends in one error line
// ("ilnet: error: ...") that contains every one of `parts`; earlier lines may
// only be progress reports and warnings.
inline void expect_clean_error(const CommandResult& r, const std::vector<std::string>& parts) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_FALSE(r.err.empty());
  ASSERT_EQ(r.err.back(), '\n') << r.err;
  const auto start = r.err.rfind('\n', r.err.size() - 2);
  const std::string last = r.err.substr(start == std::string::npos ? 0 : start + 1);
  const std::string before = r.err.substr(0, r.err.size() - last.size());
  EXPECT_EQ(last.rfind("ilnet: error: ", 0), 0u) << r.err;
  EXPECT_EQ(before.find("error"), std::string::npos) << "noise before the error line: " << r.err;
  EXPECT_EQ(before.find("WARN"), std::string::npos) << "noise before the error line: " << r.err;
  for (const auto& p : parts) EXPECT_NE(last.find(p), std::string::npos) << "'" << p << "' not in: " << r.err;
}

// A synthetic OTB sequence `dir/name` of `frames` frames.
inline fs::path make_sequence(const TempDir& dir, const std::string& name, int frames = 15) {
  SyntheticScene scene;
  scene.frames = frames;
  scene.write_otb(dir / name);
  return dir / name;
}

}  // namespace ilnet::test
