#pragma once
// The benchmarks' dataset layouts written by the tests (UAV123, LaSOT,
// GOT-10k, TrackingNet, VOT) from a sequence's frames (linked) and boxes.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ilnet/data.hpp"
#include "test_util.hpp"

namespace ilnet::test {

// A sequence to lay out: its frame files and 0-based boxes.
struct Source {
  std::vector<fs::path> frames;
  std::vector<Box> boxes;
};

inline Source source_of_otb(const fs::path& dir) {
  const Sequence s = load_otb_sequence(dir);
  return {s.frames, s.groundtruth};
}

inline Source synthetic(const TempDir& dir, int frames = 8) {
  SyntheticScene scene;
  scene.frames = frames;
  scene.write_otb(dir / "src");
  return source_of_otb(dir / "src");
}

inline std::string numbered(long n, int digits, const std::string& ext = ".jpg") {
  char name[32];
  std::snprintf(name, sizeof name, "%0*ld", digits, n);
  return name + ext;
}

// Links frames first..last (0-based indices into src) as dir/<number>.jpg.
inline void link_frames(const Source& src, const fs::path& dir, int digits, long first_number, std::size_t from = 0,
                 std::size_t to = std::size_t(-1)) {
  fs::create_directories(dir);
  for (std::size_t i = from; i < std::min(to, src.frames.size()); ++i)
    fs::create_symlink(fs::absolute(src.frames[i]), dir / numbered(first_number + long(i - from), digits));
}

inline std::string box_lines(const std::vector<Box>& boxes, std::size_t from = 0, std::size_t to = std::size_t(-1)) {
  std::string text;
  for (std::size_t i = from; i < std::min(to, boxes.size()); ++i) text += format_file_box(boxes[i]) + "\n";
  return text;
}

inline std::string flags_line(std::size_t n, std::size_t set_at, const std::string& sep) {
  std::string text;
  for (std::size_t i = 0; i < n; ++i) text += (i ? sep : "") + std::string(i == set_at ? "1" : "0");
  return text + "\n";
}

inline fs::path write_uav123(const Source& src, const fs::path& root) {
  const std::size_t n = src.frames.size();
  link_frames(src, root / "data_seq" / "UAV123" / "scene", 6, 1);
  // Frame 2 absent: UAV123 writes NaN for it.
  write_file(root / "anno" / "UAV123" / "scene.txt", box_lines(src.boxes, 0, 1) + "NaN,NaN,NaN,NaN\n" + box_lines(src.boxes, 2));
  write_file(root / "anno" / "UAV123" / "att" / "scene.txt", "1,0,0,1,0,0,0,0,0,0,0,1\n");
  // A part of a longer video: frames 3..n of `scene`, as configSeqs.m says.
  write_file(root / "anno" / "UAV123" / "scene_2.txt", box_lines(src.boxes, 2));
  write_file(root / "configSeqs.m", "seqUAV123={struct('name','scene','path','D:\\UAV123\\data_seq\\UAV123\\scene\\','startFrame',1,'endFrame'," +
                                        std::to_string(n) + ",'nz',6,'ext','jpg','init_rect',[0,0,0,0]),...\n"
                                        "struct('name','scene_2','path','D:\\UAV123\\data_seq\\UAV123\\scene\\','startFrame',3,'endFrame'," +
                                        std::to_string(n) + ",'nz',6,'ext','jpg','init_rect',[0,0,0,0])};\n");
  return root;
}

inline fs::path write_lasot(const Source& src, const fs::path& root) {
  for (const char* name : {"cat-1", "cat-2"}) {
    const fs::path seq = root / "cat" / name;
    link_frames(src, seq / "img", 8, 1);
    write_file(seq / "groundtruth.txt", box_lines(src.boxes));
    write_file(seq / "full_occlusion.txt", flags_line(src.frames.size(), 3, ","));
    write_file(seq / "out_of_view.txt", flags_line(src.frames.size(), 5, ","));
    write_file(seq / "nlp.txt", "a cat\n");
  }
  write_file(root / "testing_set.txt", "cat-2\n");
  return root;
}

inline fs::path write_got10k(const Source& src, const fs::path& root, bool test_split) {
  const std::string name = test_split ? "GOT-10k_Test_000001" : "GOT-10k_Val_000001";
  const fs::path seq = root / name;
  link_frames(src, seq, 8, 1);
  write_file(seq / "groundtruth.txt", box_lines(src.boxes, 0, test_split ? 1 : std::size_t(-1)));
  if (!test_split) {
    write_file(seq / "absence.label", flags_line(src.frames.size(), 4, "\n"));
    std::string cover;
    for (std::size_t i = 0; i < src.frames.size(); ++i) cover += i == 6 ? "0\n" : "8\n";
    write_file(seq / "cover.label", cover);
    write_file(seq / "meta_info.ini", "[METAINFO]\nurl: https://youtu.be/x\nresolution: (160, 120)\n");
  }
  write_file(root / "list.txt", name + "\n");
  return root;
}

inline fs::path write_trackingnet(const Source& src, const fs::path& root, bool test_split) {
  link_frames(src, root / "frames" / "clip", 1, 0);
  write_file(root / "anno" / "clip.txt", box_lines(src.boxes, 0, test_split ? 1 : std::size_t(-1)));
  return root;
}

inline fs::path write_vot(const Source& src, const fs::path& root) {
  link_frames(src, root / "scene" / "color", 8, 1);
  std::string gt;
  for (const Box& b0 : src.boxes) {  // the box's four corners, as VOT writes polygons
    const Box b = to_otb(b0);
    gt += format_box({b.x, b.y, b.x + b.w, b.y}) + "," + format_box({b.x + b.w, b.y + b.h, b.x, b.y + b.h}) + "\n";
  }
  write_file(root / "scene" / "groundtruth.txt", gt);
  write_file(root / "list.txt", "scene\n");
  return root;
}

}  // namespace ilnet::test
