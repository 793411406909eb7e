// VOT short-term as its toolkit downloads it: <seq>/color/00000001.jpg (or
// <seq>/00000001.jpg in the older stacks), groundtruth.txt of rectangles or
// polygons, list.txt. One-pass evaluation: each polygon becomes its
// axis-aligned bounding box.
#include <fstream>

#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

namespace {

fs::path frame_folder(const fs::path& seq) {
  std::error_code ec;
  return fs::is_directory(seq / "color", ec) ? seq / "color" : seq;
}

bool is_vot_sequence(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "groundtruth.txt", ec)) return false;
  return fs::is_directory(dir / "color", ec) || !list_images(dir).empty();
}

Sequence load_vot_sequence(const fs::path& dir) {
  const fs::path gt = dir / "groundtruth.txt";
  std::ifstream in(gt);
  std::string first;
  if (in && std::getline(in, first) && !first.empty() && first[0] == 'm')
    fail(gt, 1, "is a segmentation mask (VOT 2020 and later); one-pass evaluation needs rectangles or polygons");
  Sequence seq;
  seq.name = dir.filename().string();
  seq.root = dir;
  seq.frames = contiguous_frames(frame_folder(dir), "VOT frames are color/00000001.jpg, ...");
  read_sequence_groundtruth(seq, gt, false);
  return seq;
}

}  // namespace

bool is_vot(const fs::path& dir) { return any_subfolder(dir, is_vot_sequence); }

std::vector<DatasetEntry> vot_entries(const fs::path& dir) { return listed_sequences(dir, is_vot_sequence, load_vot_sequence); }

}  // namespace ilnet::formats
