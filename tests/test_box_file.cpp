#include <cmath>
#include <filesystem>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/run.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

// Expects read_box_file to throw an Error whose message starts with `prefix`
// and contains `what`, on one line.
void expect_box_file_error(const fs::path& file, const std::string& prefix, const std::string& what) {
  try {
    read_box_file(file);
    FAIL() << "no error for " << file;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

}  // namespace

TEST(BoxFile, ReadsCommaTabAndSpaceSeparators) {
  TempDir dir;
  write_file(dir / "a.txt", "1,2,3,4\n5\t6\t7\t8\r\n9 10  11 12\n  13, 14 ,15,16  \n\n\n");
  const auto boxes = read_box_file(dir / "a.txt");
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_EQ(boxes[0], (Box{0, 1, 3, 4}));  // the file is 1-based, a Box 0-based
  EXPECT_EQ(boxes[1], (Box{4, 5, 7, 8}));
  EXPECT_EQ(boxes[2], (Box{8, 9, 11, 12}));
  EXPECT_EQ(boxes[3], (Box{12, 13, 15, 16}));
}

TEST(BoxFile, VotPolygonBecomesItsAxisAlignedBox) {
  TempDir dir;
  // A rotated rectangle: corners (10,20) (30,10) (40,30) (20,40).
  write_file(dir / "vot.txt", "10,20,30,10,40,30,20,40\n1.5,2.5,11.5,2.5,11.5,7.5,1.5,7.5\n");
  const auto boxes = read_box_file(dir / "vot.txt");
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0], from_otb({10, 10, 30, 30}));
  EXPECT_EQ(boxes[1], from_otb({1.5, 2.5, 10, 5}));
}

TEST(BoxFile, AcceptsNaNResults) {
  TempDir dir;
  write_file(dir / "r.txt", "1,2,3,4\nNaN,NaN,NaN,NaN\n");
  const auto boxes = read_box_file(dir / "r.txt");
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_TRUE(std::isnan(boxes[1].x));
}

TEST(BoxFile, MalformedLineNamesFileAndLine) {
  TempDir dir;
  const auto f = dir / "gt.txt";
  write_file(f, "1,2,3,4\n1,2,x,4\n");
  expect_box_file_error(f, f.string() + ":2:", "'x' is not a number");
  write_file(f, "1,2,3,4\n1,2,3,4\n1,2,3\n");
  expect_box_file_error(f, f.string() + ":3:", "found 3 fields");
  write_file(f, "1,2,3,4\n1,2,3,4,5\n");
  expect_box_file_error(f, f.string() + ":2:", "found 5 fields");
  write_file(f, "1,2,3,4\n1,2,3,4inf\n");
  expect_box_file_error(f, f.string() + ":2:", "not a number");
  write_file(f, "1,2,3,4\n\n1,2,3,4\n");
  expect_box_file_error(f, f.string() + ":2:", "blank line");
}

TEST(BoxFile, EmptyMissingAndFolderAreErrors) {
  TempDir dir;
  write_file(dir / "empty.txt", "\n\n");
  expect_box_file_error(dir / "empty.txt", (dir / "empty.txt").string() + ":", "contains no boxes");
  expect_box_file_error(dir / "nope.txt", (dir / "nope.txt").string() + ":", "no such file");
  expect_box_file_error(dir.path(), dir.path().string() + ":", "is a folder");
}

TEST(BoxFile, ParseBoxFromText) {
  EXPECT_EQ(parse_box("1,2,3,4", "--init"), (Box{0, 1, 3, 4}));  // --init is 1-based, as box files
  EXPECT_EQ(parse_box(" 1.5 2 3\t4 ", "--init"), (Box{0.5, 1, 3, 4}));
  EXPECT_THROW(parse_box("1,2,3", "--init"), Error);
  try {
    parse_box("1,2,a,4", "--init");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--init:", 0), 0u) << e.what();
  }
}

TEST(Box, FormatKeepsIntegersAndTrimsDecimals) {
  EXPECT_EQ(format_box({1, 2, 3, 4}), "1,2,3,4");
  EXPECT_EQ(format_box({1.5, -2.25, 3.12345678, 4}), "1.5,-2.25,3.1235,4");
  EXPECT_EQ(format_box({-0.00001, 0, 1, 1}), "0,0,1,1");
}

TEST(Box, IouCentringAndCoordinateConventions) {
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {20, 20, 5, 5}), 0.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);
  EXPECT_EQ(from_otb({1, 1, 5, 6}), (Box{0, 0, 5, 6}));
  EXPECT_EQ(to_otb(from_otb({3.5, 7, 5, 6})), (Box{3.5, 7, 5, 6}));
  EXPECT_DOUBLE_EQ(area_inside({-5, -5, 10, 10}, 100, 100), 25.0);
  EXPECT_DOUBLE_EQ(area_inside({100, 0, 10, 10}, 100, 100), 0.0);
  const Box centred = box_at_centre(10, 20, 6, 8);
  EXPECT_EQ(centred, (Box{7, 16, 6, 8}));
  EXPECT_DOUBLE_EQ(centred.center_x(), 10.0);
  EXPECT_DOUBLE_EQ(centred.center_y(), 20.0);
}

TEST(BoxFile, SkipsAUtf8ByteOrderMark) {
  TempDir dir;
  write_file(dir / "bom.txt", "\xEF\xBB\xBF" "160,120,20,30\n161,121,20,30\n");
  const auto boxes = read_box_file(dir / "bom.txt");
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0], from_otb({160, 120, 20, 30}));
  // Only at the very start: a mark inside the file is still garbage.
  write_file(dir / "late.txt", "1,2,3,4\n\xEF\xBB\xBF" "160,120,20,30\n");
  expect_box_file_error(dir / "late.txt", (dir / "late.txt").string() + ":2:", "is not a number");
}

TEST(BoxFile, RejectsHexInfinityAndAbsurdMagnitudes) {
  TempDir dir;
  const auto f = dir / "gt.txt";
  write_file(f, "0x10,2,3,4\n");
  expect_box_file_error(f, f.string() + ":1:", "'0x10' is not a number");
  write_file(f, "1,2,3,4\n1,2,inf,4\n");
  expect_box_file_error(f, f.string() + ":2:", "'inf' is not a number");
  write_file(f, "1,2,3,4\n1,2,3,nan(0x1)\n");
  expect_box_file_error(f, f.string() + ":2:", "is not a number");
  write_file(f, "1,2,3,4\n1,1e300,3,4\n");
  expect_box_file_error(f, f.string() + ":2:", "'1e300' is out of range");
  write_file(f, "1,2,3,4\n1,2,3,-20000000\n");
  expect_box_file_error(f, f.string() + ":2:", "'-20000000' is out of range");
  write_file(f, "1e300,2,3,4\n");
  try {
    read_box_file(f);
    FAIL();
  } catch (const Error& e) {
    EXPECT_LT(std::string(e.what()).size(), f.string().size() + 100) << e.what();
  }
  // What is accepted: signs, decimals, exponents, NaN in any case.
  write_file(f, "+1.5,-2,3e1,4.0E+1\n-nan,NaN,nan,NAN\n.5,5.,1e-2,10000000\n");
  const auto boxes = read_box_file(f);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[0], from_otb({1.5, -2, 30, 40}));
  EXPECT_TRUE(std::isnan(boxes[1].w));
  EXPECT_EQ(boxes[2], from_otb({0.5, 5, 0.01, 1e7}));
  EXPECT_THROW(parse_box("0x10,1,1,1", "--init"), Error);
  EXPECT_THROW(parse_box("1,1,1e300,1", "--init"), Error);
}

TEST(BoxFile, ErrorsQuoteControlCharactersHarmlessly) {
  TempDir dir;
  const auto f = dir / "gt.txt";
  write_file(f, std::string("1,2,\x1b[31m,4\n"));
  expect_box_file_error(f, f.string() + ":1:", "'?[31m' is not a number");
}

TEST(Box, FormatPrintsHugeNumbersInFull) {
  // "%.4f" of 1e300 into a 64-byte buffer used to come out as a cut 66-digit number.
  EXPECT_EQ(format_box({1e300, 2, 3, 4}), "1e+300,2,3,4");
  EXPECT_EQ(format_box({-1e20, 2, 3, 4}), "-1e+20,2,3,4");
  EXPECT_EQ(format_box({123456789012.5, 2, 3, 4}), "123456789012.5,2,3,4");
}

TEST(Box, FirstBoxErrorsPrintFileCoordinates) {
  // The line "1000,1000,50,50" of a box file (1-based) used to be reported as
  // "box 999,999,50,50".
  const std::string msg = error_of([] { check_init_box(from_otb({1000, 1000, 50, 50}), 160, 120, "gt.txt:1", BoxShown::kAsInFile); });
  EXPECT_EQ(msg.rfind("gt.txt:1: box 1000,1000,50,50 lies outside the 160x120 frame", 0), 0u) << msg;
  EXPECT_NE(error_of([] { check_init_box(from_otb({1, 1, 0, 5}), 160, 120, "--init", BoxShown::kAsInFile); }).find("box 1,1,0,5 must have"),
            std::string::npos);
  // 1-based: x = 161 is the first column past a 160-wide frame, x = 160 its last.
  EXPECT_NE(error_of([] { check_init_box(from_otb({161, 1, 5, 5}), 160, 120, "--init"); }), "");
  EXPECT_EQ(error_of([] { check_init_box(from_otb({160, 120, 5, 5}), 160, 120, "--init"); }), "");
  // A library caller's box (0-based) is printed as given.
  const std::string given = error_of([] { check_init_box({-100, -100, 10, 10}, 160, 120, "init"); });
  EXPECT_NE(given.find("box -100,-100,10,10 lies outside the 160x120 frame (0-based)"), std::string::npos) << given;
}

TEST(Box, RunReportsTheFirstBoxAsTheFileWroteIt) {
  class OneFrame : public FrameSource {
   public:
    bool next(cv::Mat& frame) override {
      if (done_) return false;
      frame = cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90));
      return done_ = true;
    }
    std::optional<std::size_t> size() const override { return 1; }

   private:
    bool done_ = false;
  } frames;
  TempDir dir;
  RunOptions options;
  options.boxes_out = dir / "boxes.txt";
  options.init_source = "gt.txt:1";
  auto tracker = create_tracker("kcf");
  const std::string msg = error_of([&] { run_tracker(*tracker, frames, from_otb({1000, 1000, 50, 50}), options); });
  EXPECT_NE(msg.find("gt.txt:1: box 1000,1000,50,50 lies outside"), std::string::npos) << msg;
}
