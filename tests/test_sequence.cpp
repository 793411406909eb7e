#include <filesystem>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

TEST(OtbSequence, LoadsFramesGroundTruthAndAnyDigitCount) {
  for (int digits : {1, 4, 6}) {
    TempDir dir;
    SyntheticScene scene;
    scene.frames = 12;  // 1-digit names run past 9: natural order matters
    scene.write_otb(dir / "Seq", digits, ".png", "\t");
    const Sequence seq = load_otb_sequence(dir / "Seq");
    EXPECT_EQ(seq.name, "Seq");
    ASSERT_EQ(seq.frames.size(), 12u) << digits;
    ASSERT_EQ(seq.groundtruth.size(), 12u);
    EXPECT_EQ(seq.frames[9].stem().string().back(), '0');  // frame 10
    EXPECT_EQ(seq.groundtruth[0], scene.box(0));  // written 1-based, read back 0-based
    EXPECT_EQ(seq.groundtruth[11], scene.box(11));
  }
}

TEST(OtbSequence, MetaStartEndFrameAndGroundTruthSkip) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 10;
  scene.write_otb(dir / "S", 4, ".jpg", ",");
  // Frames 3..8 of 10, ground truth keeps all 10 lines: skip the first 2.
  write_file(dir / "S" / "otb_meta.json", R"({"startFrame": 3, "endFrame": 8, "gt_skip": 2, "attributes": "SV, OCC"})");
  const Sequence seq = load_otb_sequence(dir / "S");
  ASSERT_EQ(seq.frames.size(), 6u);
  EXPECT_EQ(seq.frames.front().filename(), "0003.jpg");
  EXPECT_EQ(seq.start_frame, 3);
  ASSERT_EQ(seq.groundtruth.size(), 6u);
  EXPECT_EQ(seq.groundtruth[0], scene.box(2));
  EXPECT_EQ(seq.attributes, (std::vector<std::string>{"SV", "OCC"}));
}

TEST(OtbSequence, MissingFrameIsAnError) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 6;
  scene.write_otb(dir / "S");
  fs::remove(dir / "S" / "img" / "0004.jpg");
  const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
  EXPECT_NE(msg.find((dir / "S" / "img" / "0004.jpg").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing frame 4"), std::string::npos) << msg;
}

TEST(OtbSequence, ShortGroundTruthIsAnError) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 6;
  scene.write_otb(dir / "S");
  write_file(dir / "S" / "groundtruth_rect.txt", "1,2,3,4\n1,2,3,4\n");
  const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
  EXPECT_NE(msg.find("groundtruth_rect.txt: has 2 boxes for 6 frames"), std::string::npos) << msg;
}

TEST(OtbSequence, EmptyImageFolderAndMissingImgAreErrors) {
  TempDir dir;
  fs::create_directories(dir / "S" / "img");
  write_file(dir / "S" / "groundtruth_rect.txt", "1,2,3,4\n");
  EXPECT_NE(error_of([&] { load_otb_sequence(dir / "S"); }).find("contains no images"), std::string::npos);
  fs::remove_all(dir / "S" / "img");
  EXPECT_NE(error_of([&] { load_otb_sequence(dir / "S"); }).find("img: no such folder"), std::string::npos);
}

TEST(OtbSequence, BadMetaIsAnError) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 3;
  scene.write_otb(dir / "S");
  write_file(dir / "S" / "otb_meta.json", "{ not json");
  EXPECT_NE(error_of([&] { load_otb_sequence(dir / "S"); }).find("otb_meta.json: invalid JSON"), std::string::npos);
  write_file(dir / "S" / "otb_meta.json", R"({"startFrame": "one"})");
  EXPECT_NE(error_of([&] { load_otb_sequence(dir / "S"); }).find("otb_meta.json: startFrame must be an integer"),
            std::string::npos);
}

TEST(OtbSequence, MetaFrameNumbersMustBeSaneIntegers) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 3;
  scene.write_otb(dir / "S");
  const fs::path meta = dir / "S" / "otb_meta.json";
  auto error_for = [&](const std::string& json) {
    write_file(meta, json);
    return error_of([&] { load_otb_sequence(dir / "S"); });
  };
  // 4294967297 wrapped to 1, 1.5 truncated to 1, -5 gave img/00-5.jpg.
  for (const char* bad : {R"({"startFrame": 4294967297})", R"({"startFrame": 1.5})", R"({"startFrame": -5})",
                          R"({"startFrame": 0})", R"({"startFrame": true})", R"({"startFrame": 1e300})"}) {
    const std::string msg = error_for(bad);
    EXPECT_EQ(msg.rfind(meta.string() + ": startFrame must be an integer from 1 to 10000000, got ", 0), 0u)
        << bad << " -> " << msg;
  }
  EXPECT_NE(error_for(R"({"endFrame": 99999999999})").find("endFrame must be an integer"), std::string::npos);
  EXPECT_NE(error_for(R"({"endFrame": 2.5})").find("endFrame must be an integer"), std::string::npos);
  EXPECT_NE(error_for(R"({"startFrame": 3, "endFrame": 2})").find("endFrame 2 is before startFrame 3"),
            std::string::npos);
  // Found by fuzz_otb_meta: a start beyond the frames loaded zero frames.
  EXPECT_EQ(error_for(R"({"startFrame": 4})"),
            meta.string() + ": startFrame 4 is after the last frame 3 in " + (dir / "S" / "img").string());
  EXPECT_NE(error_for(R"({"gt_skip": -1})").find("gt_skip must be an integer from 0"), std::string::npos);
  EXPECT_NE(error_for(R"({"gt_skip": 0.5})").find("gt_skip must be an integer from 0"), std::string::npos);
  EXPECT_NE(error_for(R"([1, 2])").find("expected a JSON object"), std::string::npos);
  // Integral floats, as MATLAB-made files write them, are frame numbers.
  write_file(meta, R"({"startFrame": 2.0, "endFrame": 3e0})");
  const Sequence seq = load_otb_sequence(dir / "S");
  EXPECT_EQ(seq.start_frame, 2);
  EXPECT_EQ(seq.frames.size(), 2u);
}

TEST(OtbSequence, AttributeNamesWithControlCharactersAreRefused) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 3;
  scene.write_otb(dir / "S");
  const fs::path meta = dir / "S" / "otb_meta.json";
  for (const char* bad : {R"({"attributes": ["IV", "S\nV"]})", R"({"attributes": "IV,O\u0007CC"})",
                          R"({"attributes": ["a\u007fb"]})", R"({"attributes": ["../../x"]})",
                          R"({"attributes": [""]})", R"({"attributes": [3]})", R"({"attributes": 3})"}) {
    write_file(meta, bad);
    const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
    EXPECT_EQ(msg.rfind(meta.string() + ": ", 0), 0u) << bad << " -> " << msg;
    EXPECT_NE(msg.find("attribute"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // attrs.txt: one line or one a line; a control character is refused with its line.
  fs::remove(meta);
  write_file(dir / "S" / "attrs.txt", "IV, SV\r\nOCC\n");
  EXPECT_EQ(load_otb_sequence(dir / "S").attributes, (std::vector<std::string>{"IV", "SV", "OCC"}));
  write_file(dir / "S" / "attrs.txt", "IV\nS\x1bV\n");
  const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
  EXPECT_EQ(msg.rfind((dir / "S" / "attrs.txt").string() + ":2: attribute name", 0), 0u) << msg;
}

TEST(OtbSequence, HugeFrameNumberInAFileNameIsAnError) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 2;
  scene.write_otb(dir / "S");
  write_file(dir / "S" / "img" / "123456789012345678901234567890.jpg", "");
  const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
  EXPECT_NE(msg.find("123456789012345678901234567890.jpg: frame number is larger than"), std::string::npos) << msg;
}

TEST(ImageFolder, NaturalOrderAndEmptyFolder) {
  TempDir dir;
  SyntheticScene scene;
  for (const char* name : {"frame10.png", "frame2.png", "frame1.png"})
    cv::imwrite((dir / name).string(), scene.frame(0));
  write_file(dir / "notes.txt", "not an image");
  const Sequence seq = load_image_folder(dir.path());
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[0].filename(), "frame1.png");
  EXPECT_EQ(seq.frames[2].filename(), "frame10.png");
  TempDir empty;
  EXPECT_NE(error_of([&] { load_image_folder(empty.path()); }).find("contains no images"), std::string::npos);
}

TEST(Frames, ReadsImagesAndReportsUndecodableFrame) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 4;
  scene.write_otb(dir / "S");
  write_file(dir / "S" / "img" / "0003.jpg", "garbage, not a jpeg");
  auto frames = open_frames(load_otb_sequence(dir / "S"));
  cv::Mat frame;
  ASSERT_TRUE(frames->next(frame));
  EXPECT_EQ(frame.size(), cv::Size(scene.width, scene.height));
  EXPECT_EQ(frame.type(), CV_8UC3);
  ASSERT_TRUE(frames->next(frame));
  const std::string msg = error_of([&] { frames->next(frame); });
  EXPECT_NE(msg.find("0003.jpg: frame cannot be read"), std::string::npos) << msg;
}

TEST(Video, ReadsFramesAndRejectsNonVideo) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 7;
  scene.write_video(dir / "clip.avi");
  const Sequence seq = load_input(dir / "clip.avi");
  EXPECT_EQ(seq.video, dir / "clip.avi");
  auto frames = open_frames(seq);
  cv::Mat frame;
  int n = 0;
  while (frames->next(frame)) ++n;
  EXPECT_EQ(n, 7);
  write_file(dir / "fake.avi", "this is not a video");
  EXPECT_NE(error_of([&] { load_input(dir / "fake.avi"); }).find("fake.avi: cannot be opened as a video"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_input(dir / "absent.mp4"); }).find("no such file or folder"), std::string::npos);
}

TEST(Dataset, FindsSequencesAndTwoTargetFolders) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 5;
  scene.write_otb(dir / "B");
  scene.write_otb(dir / "A");
  scene.write_otb(dir / "Jog");
  fs::rename(dir / "Jog" / "groundtruth_rect.txt", dir / "Jog" / "groundtruth_rect.1.txt");
  fs::copy_file(dir / "Jog" / "groundtruth_rect.1.txt", dir / "Jog" / "groundtruth_rect.2.txt");
  fs::create_directories(dir / "not_a_sequence");
  auto all = load_dataset(dir.path());
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].name, "A");
  EXPECT_EQ(all[2].name, "Jog-1");
  EXPECT_EQ(all[3].name, "Jog-2");
  auto some = load_dataset(dir.path(), {"Jog-2", "A"});
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].name, "Jog-2");
  EXPECT_NE(error_of([&] { load_dataset(dir.path(), {"Nope"}); }).find("has no sequence 'Nope'"), std::string::npos);
  TempDir empty;
  EXPECT_NE(error_of([&] { load_dataset(empty.path()); }).find("name it with --format"), std::string::npos);
  EXPECT_NE(error_of([&] { load_dataset(empty.path(), {}, DatasetFormat::kOtb); }).find("contains no otb sequences"),
            std::string::npos);
}

TEST(Annotations, ToolkitLayoutWithMeta) {
  TempDir dir;
  write_file(dir / "groundtruth" / "T" / "groundtruth_rect.txt", "1,1,5,5\n2,2,5,5\n3,3,5,5\n4,4,5,5\n");
  write_file(dir / "groundtruth" / "U" / "groundtruth_rect.txt", "1,1,5,5\n2,2,5,5\n");
  write_file(dir / "set_meta.json", R"({"T": {"startFrame": 2, "endFrame": 4, "gt_skip": 1, "attributes": "IV"}})");
  const auto ann = load_annotations(dir.path());
  ASSERT_EQ(ann.size(), 2u);
  EXPECT_EQ(ann[0].name, "T");
  ASSERT_EQ(ann[0].groundtruth.size(), 3u);
  EXPECT_EQ(ann[0].groundtruth[0], from_otb({2, 2, 5, 5}));
  EXPECT_EQ(ann[0].attributes, std::vector<std::string>{"IV"});
  EXPECT_EQ(ann[1].groundtruth.size(), 2u);
}

TEST(Annotations, ToolkitMetaIsCheckedPerSequence) {
  TempDir dir;
  write_file(dir / "groundtruth" / "T" / "groundtruth_rect.txt", "1,1,5,5\n2,2,5,5\n3,3,5,5\n4,4,5,5\n");
  const fs::path meta = dir / "set_meta.json";
  auto error_for = [&](const std::string& json) {
    write_file(meta, json);
    return error_of([&] { load_annotations(dir.path()); });
  };
  // startFrame -5 and endFrame 2147483647 overflowed int in endFrame - startFrame + 1.
  std::string msg = error_for(R"({"T": {"startFrame": -5, "endFrame": 2147483647}})");
  EXPECT_EQ(msg.rfind(meta.string() + ": T: startFrame must be an integer", 0), 0u) << msg;
  msg = error_for(R"({"T": {"startFrame": 1, "endFrame": 3, "attributes": ["I\tV"]}})");
  EXPECT_EQ(msg.rfind(meta.string() + ": T: attribute name", 0), 0u) << msg;
  msg = error_for(R"(["T"])");
  EXPECT_EQ(msg.rfind(meta.string() + ": expected a JSON object", 0), 0u) << msg;
}

// A link stored as a file holding its target (git without symlinks; the
// development set's Couple, Crossing and DragonBaby) is followed, under its
// own name; a file that names no folder is no sequence.
TEST(Dataset, FollowsLinksStoredAsFiles) {
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 4;
  scene.write_otb(dir / "data" / "A");
  scene.write_otb(dir / "elsewhere" / "Real");
  write_file(dir / "data" / "Linked", "../elsewhere/Real\n");
  write_file(dir / "data" / "notes.txt", "some notes\n");
  write_file(dir / "data" / "Dangling", "../elsewhere/Nothing");
  fs::create_directory_symlink(dir / "elsewhere" / "Real", dir / "data" / "Symlinked");
  const auto all = load_dataset(dir / "data");
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].name, "A");
  EXPECT_EQ(all[1].name, "Linked");
  EXPECT_EQ(all[1].frames.size(), 4u);
  EXPECT_EQ(all[1].frames[0].parent_path().parent_path().filename(), "Real");
  EXPECT_EQ(all[2].name, "Symlinked");
  // `ilnet track` on such a file follows it too; one naming no folder is not
  // a sequence (read as a video, which it is not).
  const Sequence linked = load_input(dir / "data" / "Linked");
  EXPECT_EQ(linked.frames.size(), 4u);
  EXPECT_EQ(linked.groundtruth.size(), 4u);
  EXPECT_NE(error_of([&] { load_input(dir / "data" / "Dangling"); }).find("Dangling"), std::string::npos);
}

TEST(SharedData, LoadsTheDevelopmentSet) {
  ILNET_REQUIRE_SHARED();
  const fs::path dev = shared_dir() / "data" / "dev";
  if (!fs::is_directory(dev)) GTEST_SKIP() << dev << " is absent";
  const auto seqs = load_dataset(dev);
  EXPECT_EQ(seqs.size(), 18u);
  std::size_t frames = 0;
  for (const auto& s : seqs) frames += s.frames.size();
  EXPECT_EQ(frames, 6367u);
}

TEST(SharedData, LoadsTheThreeOtbSequences) {
  ILNET_REQUIRE_SHARED();
  const auto seqs = load_dataset(shared_dir() / "data" / "otb");
  ASSERT_EQ(seqs.size(), 3u);
  std::map<std::string, std::size_t> frames;
  for (const auto& s : seqs) frames[s.name] = s.frames.size();
  EXPECT_EQ(frames["Couple"], 140u);
  EXPECT_EQ(frames["Crossing"], 120u);
  EXPECT_EQ(frames["DragonBaby"], 113u);
  for (const auto& s : seqs) EXPECT_EQ(s.groundtruth.size(), s.frames.size());
  const auto ann = load_annotations(shared_dir() / "data" / "otb100");
  ASSERT_EQ(ann.size(), 100u);
  for (const auto& a : ann) {
    if (a.name == "Tiger1") {
      EXPECT_EQ(a.groundtruth.size(), 349u);
    }
  }
}

TEST(OtbSequence, DeeplyNestedMetaValuesAreNamedNotPrinted) {
  // Printing the offending value recursed once per level: a stack overflow.
  TempDir dir;
  SyntheticScene scene;
  scene.frames = 2;
  scene.write_otb(dir / "S");
  const int depth = 200000;
  write_file(dir / "S" / "otb_meta.json",
             "{\"startFrame\": " + std::string(depth, '[') + std::string(depth, ']') + "}");
  const std::string msg = error_of([&] { load_otb_sequence(dir / "S"); });
  EXPECT_NE(msg.find("startFrame must be an integer from 1 to 10000000, got a list"), std::string::npos) << msg;
}
