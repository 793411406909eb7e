// GOT-10k as its archives unpack, one split a folder: <seq>/00000001.jpg,
// groundtruth.txt (the test split: the first frame's box only),
// absence.label, cover.label, meta_info.ini and the split's list.txt.
#include <fstream>
#include <regex>

#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

namespace {

bool is_got10k_sequence(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "groundtruth.txt", ec) &&
         (fs::exists(dir / "absence.label", ec) || fs::exists(dir / "cover.label", ec) ||
          fs::exists(dir / "meta_info.ini", ec) || dir.filename().string().rfind("GOT-10k_", 0) == 0);
}

// meta_info.ini's "resolution: (1280, 720)", when it has one.
void read_resolution(Sequence& seq, const fs::path& file) {
  std::ifstream in(file);
  if (!in) return;  // optional: the frames say it too
  static const std::regex resolution(R"(^\s*resolution\s*:\s*\(\s*(\d{1,6})\s*,\s*(\d{1,6})\s*\)\s*$)");
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (std::regex_match(line, m, resolution)) {
      seq.width = std::stoi(m[1].str()), seq.height = std::stoi(m[2].str());
      if (seq.width < 1 || seq.height < 1) fail(file, "resolution " + m[1].str() + "x" + m[2].str() + " is empty");
      return;
    }
  }
}

Sequence load_got10k_sequence(const fs::path& dir) {
  Sequence seq;
  seq.name = dir.filename().string();
  seq.root = dir;
  seq.frames = contiguous_frames(dir, "GOT-10k frames are 00000001.jpg, ...");
  read_sequence_groundtruth(seq, dir / "groundtruth.txt", true);
  std::error_code ec;
  if (seq.scored && fs::exists(dir / "absence.label", ec)) mark_absent(seq, read_labels(dir / "absence.label", seq.frames.size(), 1));
  // cover.label: 0 (fully occluded) to 8 (fully visible); the toolkit scores frames with cover > 0.
  if (seq.scored && fs::exists(dir / "cover.label", ec))
    mark_absent(seq, read_labels(dir / "cover.label", seq.frames.size(), 8), true);
  read_resolution(seq, dir / "meta_info.ini");
  return seq;
}

bool has_groundtruth(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "groundtruth.txt", ec);
}

}  // namespace

bool is_got10k(const fs::path& dir) { return any_subfolder(dir, is_got10k_sequence); }

std::vector<DatasetEntry> got10k_entries(const fs::path& dir) { return listed_sequences(dir, has_groundtruth, load_got10k_sequence); }

}  // namespace ilnet::formats
