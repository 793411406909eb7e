#include <cmath>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "test_util.hpp"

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
  EXPECT_EQ(boxes[0], (Box{1, 2, 3, 4}));
  EXPECT_EQ(boxes[1], (Box{5, 6, 7, 8}));
  EXPECT_EQ(boxes[2], (Box{9, 10, 11, 12}));
  EXPECT_EQ(boxes[3], (Box{13, 14, 15, 16}));
}

TEST(BoxFile, VotPolygonBecomesItsAxisAlignedBox) {
  TempDir dir;
  // A rotated rectangle: corners (10,20) (30,10) (40,30) (20,40).
  write_file(dir / "vot.txt", "10,20,30,10,40,30,20,40\n1.5,2.5,11.5,2.5,11.5,7.5,1.5,7.5\n");
  const auto boxes = read_box_file(dir / "vot.txt");
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0], (Box{10, 10, 30, 30}));
  EXPECT_EQ(boxes[1], (Box{1.5, 2.5, 10, 5}));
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
  EXPECT_EQ(parse_box("1,2,3,4", "--init"), (Box{1, 2, 3, 4}));
  EXPECT_EQ(parse_box(" 1.5 2 3\t4 ", "--init"), (Box{1.5, 2, 3, 4}));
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

TEST(Box, IouAndCoordinateConventions) {
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {20, 20, 5, 5}), 0.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 0, 10}, {0, 0, 10, 10}), 0.0);
  EXPECT_EQ(from_otb({1, 1, 5, 6}), (Box{0, 0, 5, 6}));
  EXPECT_EQ(to_otb(from_otb({3.5, 7, 5, 6})), (Box{3.5, 7, 5, 6}));
  EXPECT_DOUBLE_EQ(area_inside({-5, -5, 10, 10}, 100, 100), 25.0);
  EXPECT_DOUBLE_EQ(area_inside({100, 0, 10, 10}, 100, 100), 0.0);
}
