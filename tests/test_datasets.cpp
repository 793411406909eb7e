// The benchmarks' dataset layouts: each built here in its real layout from a
// shared sequence (or a synthetic one), detected, read, and refused cleanly
// when malformed.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "dataset_layouts.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

void expect_same_boxes(const std::vector<Box>& got, const std::vector<Box>& want, std::size_t offset = 0) {
  ASSERT_EQ(got.size() + offset, want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(got[i].x)) continue;
    EXPECT_NEAR(got[i].x, want[i + offset].x, 1e-9) << i;
    EXPECT_NEAR(got[i].y, want[i + offset].y, 1e-9) << i;
    EXPECT_NEAR(got[i].w, want[i + offset].w, 1e-9) << i;
    EXPECT_NEAR(got[i].h, want[i + offset].h, 1e-9) << i;
  }
}

}  // namespace

// Every layout, built from one real OTB sequence (Crossing: 120 frames), is
// detected and reads back its frames and ground truth.
TEST(Datasets, EveryLayoutBuiltFromARealSequenceIsDetectedAndReadBack) {
  ILNET_REQUIRE_SHARED();
  TempDir dir;
  const Source src = source_of_otb(shared_dir() / "data" / "otb" / "Crossing");
  const std::size_t n = src.frames.size();
  ASSERT_EQ(n, 120u);

  const fs::path uav = write_uav123(src, dir / "UAV123");
  EXPECT_EQ(detect_dataset_format(uav), DatasetFormat::kUav123);
  auto seqs = load_dataset(uav);
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[0].name, "scene");
  EXPECT_EQ(seqs[0].frames.size(), n);
  EXPECT_EQ(seqs[0].absent, [&] { std::vector<std::uint8_t> a(n, 0); a[1] = 1; return a; }());
  EXPECT_EQ(seqs[0].attributes, (std::vector<std::string>{"SV", "FM", "SOB"}));
  EXPECT_EQ(seqs[1].name, "scene_2");
  ASSERT_EQ(seqs[1].frames.size(), n - 2);
  EXPECT_EQ(seqs[1].frames.front().filename(), "000003.jpg");
  expect_same_boxes(seqs[1].groundtruth, src.boxes, 2);

  const fs::path lasot = write_lasot(src, dir / "LaSOT");
  EXPECT_EQ(detect_dataset_format(lasot), DatasetFormat::kLasot);
  seqs = load_dataset(lasot);
  ASSERT_EQ(seqs.size(), 1u);  // testing_set.txt keeps cat-2
  EXPECT_EQ(seqs[0].name, "cat-2");
  EXPECT_EQ(seqs[0].frames.size(), n);
  expect_same_boxes(seqs[0].groundtruth, src.boxes);
  ASSERT_EQ(seqs[0].absent.size(), n);
  EXPECT_EQ(seqs[0].absent[3] + seqs[0].absent[5], 2);  // full occlusion, out of view
  EXPECT_EQ(std::count(seqs[0].absent.begin(), seqs[0].absent.end(), 1), 2);

  const fs::path got = write_got10k(src, dir / "GOT-10k" / "val", false);
  EXPECT_EQ(detect_dataset_format(got), DatasetFormat::kGot10k);
  seqs = load_dataset(got);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_TRUE(seqs[0].scored);
  expect_same_boxes(seqs[0].groundtruth, src.boxes);
  EXPECT_EQ(seqs[0].absent[4] + seqs[0].absent[6], 2);  // absence.label, cover 0
  EXPECT_EQ(std::count(seqs[0].absent.begin(), seqs[0].absent.end(), 1), 2);
  EXPECT_EQ(seqs[0].width, 160);
  EXPECT_EQ(seqs[0].height, 120);

  const fs::path got_test = write_got10k(src, dir / "GOT-10k" / "test", true);
  seqs = load_dataset(got_test);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_FALSE(seqs[0].scored);
  ASSERT_EQ(seqs[0].groundtruth.size(), n);  // the first box, then NaN
  EXPECT_EQ(seqs[0].groundtruth[0], src.boxes[0]);
  EXPECT_TRUE(std::isnan(seqs[0].groundtruth[1].x));

  const fs::path tn = write_trackingnet(src, dir / "TrackingNet" / "TEST", true);
  EXPECT_EQ(detect_dataset_format(tn), DatasetFormat::kTrackingNet);
  seqs = load_dataset(tn);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].frames.size(), n);
  EXPECT_EQ(seqs[0].frames[10].filename(), "10.jpg");
  EXPECT_FALSE(seqs[0].scored);

  const fs::path vot = write_vot(src, dir / "VOT");
  EXPECT_EQ(detect_dataset_format(vot), DatasetFormat::kVot);
  seqs = load_dataset(vot);
  ASSERT_EQ(seqs.size(), 1u);
  expect_same_boxes(seqs[0].groundtruth, src.boxes);

  // And the OTB folder itself is still OTB.
  EXPECT_EQ(detect_dataset_format(shared_dir() / "data" / "otb"), DatasetFormat::kOtb);
}

TEST(Datasets, FormatNamesRoundTripAndAnUnknownOneListsTheKnown) {
  for (auto f : {DatasetFormat::kAuto, DatasetFormat::kOtb, DatasetFormat::kUav123, DatasetFormat::kLasot,
                 DatasetFormat::kGot10k, DatasetFormat::kTrackingNet, DatasetFormat::kVot})
    EXPECT_EQ(parse_dataset_format(format_name(f)), f);
  const std::string msg = error_of([] { parse_dataset_format("lasot2"); });
  EXPECT_NE(msg.find("unknown dataset format 'lasot2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("got10k"), std::string::npos) << msg;
}

TEST(Datasets, AFolderOfNoKnownLayoutAsksForFormat) {
  TempDir dir;
  fs::create_directories(dir / "empty" / "x");
  const std::string msg = error_of([&] { load_dataset(dir / "empty"); });
  EXPECT_NE(msg.find((dir / "empty").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("--format"), std::string::npos) << msg;
}

TEST(Datasets, AWrongFormatNamedIsAClearError) {
  TempDir dir;
  const fs::path lasot = write_lasot(synthetic(dir), dir / "LaSOT");
  const std::string msg = error_of([&] { load_dataset(lasot, {}, DatasetFormat::kGot10k); });
  EXPECT_NE(msg.find("contains no got10k sequences"), std::string::npos) << msg;
  const std::string otb = error_of([&] { load_dataset(lasot, {}, DatasetFormat::kOtb); });
  EXPECT_NE(otb.find("contains no otb sequences"), std::string::npos) << otb;
}

// Each malformed file is a one-line error naming it.
TEST(Datasets, MalformedFilesAreOneLineErrorsNamingTheFile) {
  TempDir dir;
  const Source src = synthetic(dir);
  const std::size_t n = src.frames.size();
  auto expect_error = [](const std::function<void()>& f, const fs::path& file, const std::string& what) {
    const std::string msg = error_of(f);
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  };

  const fs::path lasot = write_lasot(src, dir / "LaSOT");
  const fs::path occ = lasot / "cat" / "cat-2" / "full_occlusion.txt";
  write_file(occ, flags_line(n - 1, 0, ","));
  expect_error([&] { load_dataset(lasot); }, occ, "labels for " + std::to_string(n) + " frames");
  write_file(occ, flags_line(n, 0, ",") + "2\n");
  expect_error([&] { load_dataset(lasot); }, occ, "not an integer from 0 to 1");
  write_file(occ, flags_line(n, 0, ","));
  write_file(lasot / "testing_set.txt", "cat-2\ncat-9\n");
  expect_error([&] { load_dataset(lasot); }, lasot / "testing_set.txt", "'cat-9'");
  write_file(lasot / "testing_set.txt", "cat-2\n../x\n");
  expect_error([&] { load_dataset(lasot); }, lasot / "testing_set.txt", "is not a sequence name");
  write_file(lasot / "testing_set.txt", "cat-2\n");
  fs::remove(lasot / "cat" / "cat-2" / "img" / numbered(3, 8));
  expect_error([&] { load_dataset(lasot); }, lasot / "cat" / "cat-2" / "img" / numbered(3, 8), "missing frame 3");

  const fs::path got = write_got10k(src, dir / "GOT", false);
  const fs::path gt = got / "GOT-10k_Val_000001" / "groundtruth.txt";
  write_file(gt, box_lines(src.boxes, 0, 3));
  expect_error([&] { load_dataset(got); }, gt, "has 3 boxes for " + std::to_string(n) + " frames");
  write_file(gt, "1,2,0,4\n");
  expect_error([&] { load_dataset(got); }, gt, "positive size");
  write_file(gt, box_lines(src.boxes));
  write_file(got / "GOT-10k_Val_000001" / "cover.label", "8\n9\n");
  expect_error([&] { load_dataset(got); }, got / "GOT-10k_Val_000001" / "cover.label", "from 0 to 8");
  write_file(got / "list.txt", "GOT-10k_Val_000001\nGOT-10k_Val_000002\n");
  expect_error([&] { load_dataset(got); }, got / "list.txt", "GOT-10k_Val_000002");
  write_file(got / "list.txt", "GOT-10k_Val_000001\nGOT-10k_Val_000001\n");
  expect_error([&] { load_dataset(got); }, got / "list.txt", "a second time");

  const fs::path uav = write_uav123(src, dir / "UAV");
  fs::remove(uav / "configSeqs.m");
  expect_error([&] { load_dataset(uav); }, uav / "anno" / "UAV123" / "scene_2.txt", "configSeqs.m");
  write_file(uav / "configSeqs.m", "struct('name','scene','path','x\\scene\\','startFrame',1,'endFrame',2)\n");
  expect_error([&] { load_dataset(uav); }, uav / "configSeqs.m", "no frame range for 'scene_2'");
  write_file(uav / "anno" / "UAV123" / "att" / "scene.txt", "1,0,1\n");
  expect_error([&] { load_dataset(uav, {"scene"}); }, uav / "anno" / "UAV123" / "att" / "scene.txt", "3 labels for 12");

  const fs::path tn = write_trackingnet(src, dir / "TN", false);
  write_file(tn / "anno" / "other.txt", "1,1,5,5\n");
  expect_error([&] { load_dataset(tn); }, tn / "anno" / "other.txt", "has no frame folder");

  const fs::path vot = write_vot(src, dir / "VOT");
  write_file(vot / "scene" / "groundtruth.txt", "m1,2,3\n");
  expect_error([&] { load_dataset(vot); }, vot / "scene" / "groundtruth.txt", "segmentation mask");
  write_file(vot / "scene" / "groundtruth.txt", "1,2,3\n");
  expect_error([&] { load_dataset(vot); }, vot / "scene" / "groundtruth.txt", "expected 4 numbers");
}

// --sequences reads only the named sequences: a broken one elsewhere in the
// dataset does not stop a run over the others.
TEST(Datasets, OnlyTheNamedSequencesAreRead) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path got = write_got10k(src, dir / "GOT", false);
  fs::create_directories(got / "GOT-10k_Val_000002");
  write_file(got / "GOT-10k_Val_000002" / "groundtruth.txt", "broken\n");
  write_file(got / "list.txt", "GOT-10k_Val_000001\nGOT-10k_Val_000002\n");
  EXPECT_EQ(load_dataset(got, {"GOT-10k_Val_000001"}).size(), 1u);
  EXPECT_NE(error_of([&] { load_dataset(got); }).find("GOT-10k_Val_000002"), std::string::npos);
  EXPECT_NE(error_of([&] { load_dataset(got, {"nope"}); }).find("has no sequence 'nope'"), std::string::npos);
}

// A dangling link (a sequence moved away) is no sequence and no frame: the
// rest of the dataset still loads and detects.
TEST(Datasets, DanglingLinksAreSkipped) {
  TempDir dir;
  const Source src = synthetic(dir);
  const fs::path lasot = write_lasot(src, dir / "LaSOT");
  fs::create_symlink(dir / "gone", lasot / "dog");
  fs::create_symlink(dir / "gone", lasot / "cat" / "cat-3");
  fs::create_symlink(dir / "gone.jpg", lasot / "cat" / "cat-2" / "img" / "x.jpg");
  EXPECT_EQ(detect_dataset_format(lasot), DatasetFormat::kLasot);
  const auto seqs = load_dataset(lasot);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].frames.size(), src.frames.size());
  const fs::path otb = dir / "otb";
  fs::create_directories(otb);
  fs::create_symlink(fs::absolute(dir / "src"), otb / "S");
  fs::create_symlink(dir / "gone", otb / "Moved");
  EXPECT_EQ(load_dataset(otb).size(), 1u);
}

TEST(Datasets, AnnotationsOfEveryLayoutCarryItsFormatAndAbsentFrames) {
  TempDir dir;
  const Source src = synthetic(dir);
  const auto annotations = load_annotations(write_lasot(src, dir / "LaSOT"));
  ASSERT_EQ(annotations.size(), 1u);
  EXPECT_EQ(annotations[0].format, DatasetFormat::kLasot);
  EXPECT_EQ(annotations[0].absent.size(), src.frames.size());
  EXPECT_EQ(annotations[0].groundtruth.size(), src.frames.size());
}
