// Helpers shared by the dataset readers: folder and name lists, label files,
// ground truth against the frames.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"
#include "text.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

void keep_only(std::vector<std::string>& names, const std::vector<std::string>& only, const fs::path& dir) {
  if (only.empty()) return;
  for (const auto& want : only)
    if (std::find(names.begin(), names.end(), want) == names.end()) fail(dir, "has no sequence '" + want + "'");
  names = only;
}

std::vector<fs::path> subfolders(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& entry : list_folder(dir))
    if (is_folder(entry)) out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<DatasetEntry> listed_sequences(const fs::path& dir, bool (*is_sequence)(const fs::path&),
                                           Sequence (*load)(const fs::path&)) {
  std::vector<DatasetEntry> out;
  const fs::path list = dir / "list.txt";
  std::error_code ec;
  if (fs::is_regular_file(list, ec)) {
    for (const auto& name : read_name_list(list)) {
      if (!fs::is_regular_file(dir / name / "groundtruth.txt", ec))
        fail(list, "names '" + name + "', but " + (dir / name / "groundtruth.txt").string() + " is missing");
      out.push_back({name, [seq = dir / name, load] { return load(seq); }});
    }
    return out;
  }
  for (const auto& seq : subfolders(dir))
    if (is_sequence(seq)) out.push_back({seq.filename().string(), [seq, load] { return load(seq); }});
  return out;
}

bool any_subfolder(const fs::path& dir, bool (*is_sequence)(const fs::path&)) {
  const auto folders = subfolders(dir);
  return std::any_of(folders.begin(), folders.end(), is_sequence);
}

std::vector<std::string> read_name_list(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::vector<std::string> names;
  std::set<std::string> seen;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string name = trim(line);
    if (name.empty()) continue;
    const bool bad = name == "." || name == ".." || name.size() > 255 ||
                     std::any_of(name.begin(), name.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f || c == '/' || c == '\\'; });
    if (bad) fail(file, line_no, "is not a sequence name (a plain folder name, one a line)");
    if (!seen.insert(name).second) fail(file, line_no, "names '" + name + "' a second time");
    names.push_back(name);
  }
  if (in.bad()) fail(file, "read error");
  return names;
}

std::vector<int> read_labels(const fs::path& file, std::size_t frames, int max_value) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::vector<int> labels;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    for (const auto& token : split_numbers_line(trim(line))) {
      double v = 0;
      if (!parse_double(token, v) || v != std::floor(v) || v < 0 || v > max_value)
        fail(file, line_no, "label '" + token.substr(0, 20) + "' is not an integer from 0 to " + std::to_string(max_value));
      labels.push_back(int(v));
    }
  }
  if (in.bad()) fail(file, "read error");
  if (labels.size() != frames)
    fail(file, "has " + std::to_string(labels.size()) + " labels for " + std::to_string(frames) + " frames");
  return labels;
}

void mark_absent(Sequence& seq, const std::vector<int>& flags, bool absent_when_zero) {
  seq.absent.resize(seq.frames.size(), 0);
  for (std::size_t i = 0; i < flags.size() && i < seq.absent.size(); ++i)
    if ((flags[i] != 0) != absent_when_zero) seq.absent[i] = 1;
}

void read_sequence_groundtruth(Sequence& seq, const fs::path& file, bool first_only_allowed) {
  seq.groundtruth_file = file;
  seq.groundtruth = read_box_file(file);
  const std::size_t frames = seq.frames.size(), boxes = seq.groundtruth.size();
  if (boxes == 1 && frames > 1 && first_only_allowed) {
    seq.scored = false;  // a test split: the server holds the rest
    seq.groundtruth.resize(frames, Box{std::nan(""), std::nan(""), std::nan(""), std::nan("")});
  } else if (boxes != frames) {
    fail(file, "has " + std::to_string(boxes) + " boxes for " + std::to_string(frames) + " frames" +
                   (first_only_allowed ? " (one a frame, or the first frame's alone)" : ""));
  }
  if (!seq.groundtruth.front().valid()) fail(file, 1, "the first frame's box must be a box of positive size");
  if (!seq.scored) return;
  std::vector<int> nan_boxes(frames, 0);
  bool any = false;
  for (std::size_t i = 0; i < frames; ++i) {
    const Box& b = seq.groundtruth[i];
    if (std::isnan(b.x) || std::isnan(b.y) || std::isnan(b.w) || std::isnan(b.h)) nan_boxes[i] = 1, any = true;
  }
  if (any) mark_absent(seq, nan_boxes);
}

}  // namespace ilnet::formats
