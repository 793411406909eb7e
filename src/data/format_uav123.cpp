// UAV123 as its archive unpacks: data_seq/UAV123/<video>/000001.jpg and
// anno/UAV123/<seq>.txt, where a long video is annotated in parts
// (bird1_1, bird1_2, ...) whose frame ranges the toolkit's configSeqs.m
// gives.
#include <fstream>
#include <map>
#include <optional>
#include <regex>

#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"
#include "sequence_meta.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

namespace {

const char* const kSubset = "UAV123";

// The attribute order of anno/UAV123/att/<seq>.txt (the UAV123 paper's table).
const char* const kAttributes[] = {"SV", "ARC", "LR", "FM", "FOC", "POC", "OV", "BC", "IV", "VC", "CM", "SOB"};

struct FrameRange {
  std::string folder;
  long first = 0, last = 0;
};

// configSeqs.m: struct('name','bird1_1','path','...\bird1\','startFrame',1,'endFrame',253,...).
std::map<std::string, FrameRange> read_config_seqs(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  static const std::regex entry(
      R"('name'\s*,\s*'([^']+)'\s*,\s*'path'\s*,\s*'([^']*)'\s*,\s*'startFrame'\s*,\s*(\d{1,8})\s*,\s*'endFrame'\s*,\s*(\d{1,8}))");
  std::map<std::string, FrameRange> out;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    std::smatch m;
    if (!std::regex_search(line, m, entry)) continue;
    std::string path = m[2].str();
    while (!path.empty() && (path.back() == '/' || path.back() == '\\')) path.pop_back();
    const std::size_t cut = path.find_last_of("/\\");
    FrameRange r{cut == std::string::npos ? path : path.substr(cut + 1), std::stol(m[3].str()), std::stol(m[4].str())};
    if (r.folder.empty() || r.folder == "." || r.folder == ".." || r.first < 1 || r.last < r.first)
      fail(file, line_no, "sequence '" + m[1].str() + "' has no folder or an empty frame range");
    out[m[1].str()] = r;
  }
  if (in.bad()) fail(file, "read error");
  return out;
}

std::optional<fs::path> config_seqs_file(const fs::path& dir) {
  std::error_code ec;
  for (const fs::path& p : {dir / "configSeqs.m", dir / "anno" / "configSeqs.m", dir.parent_path() / "configSeqs.m"})
    if (fs::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

std::vector<std::string> read_attribute_vector(const fs::path& file) {
  const auto flags = read_labels(file, std::size(kAttributes), 1);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < flags.size(); ++i)
    if (flags[i]) out.push_back(kAttributes[i]);
  return out;
}

}  // namespace

bool is_uav123(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "anno" / kSubset, ec) && fs::is_directory(dir / "data_seq" / kSubset, ec);
}

std::vector<DatasetEntry> uav123_entries(const fs::path& dir) {
  const fs::path anno = dir / "anno" / kSubset, data = dir / "data_seq" / kSubset;
  std::error_code ec;
  if (!fs::is_directory(data, ec)) fail(data, "no such folder (UAV123 keeps its frames in data_seq/UAV123/<seq>/)");
  std::vector<fs::path> files;
  for (const auto& entry : list_folder(anno))
    if (entry.path().extension() == ".txt" && is_file(entry)) files.push_back(entry.path());
  // Read once, when a sequence needs it.
  auto ranges = std::make_shared<std::optional<std::map<std::string, FrameRange>>>();
  const auto config = config_seqs_file(dir);
  std::vector<DatasetEntry> out;
  for (const auto& file : files) {
    const std::string name = file.stem().string();
    out.push_back({name, [=] {
                     Sequence seq;
                     seq.name = name;
                     seq.root = data / name;
                     if (fs::is_directory(data / name)) {
                       seq.frames = contiguous_frames(data / name, "UAV123 frames are 000001.jpg, ...");
                     } else {
                       if (!config)
                         fail(file, "has no frame folder " + (data / name).string() +
                                        " and no configSeqs.m (the UAV123 toolkit's list of frame ranges) is in " +
                                        dir.string() + " to say which video's frames it annotates");
                       if (!*ranges) *ranges = read_config_seqs(*config);
                       const auto r = (*ranges)->find(name);
                       if (r == (*ranges)->end())
                         fail(*config, "gives no frame range for '" + name + "' (annotated in " + file.string() + ")");
                       seq.root = data / r->second.folder;
                       seq.start_frame = int(r->second.first);
                       const auto numbered = numbered_images(seq.root, "UAV123 frames are 000001.jpg, ...");
                       seq.frames = frame_range(numbered, seq.root, r->second.first, r->second.last);
                     }
                     read_sequence_groundtruth(seq, file, false);
                     const fs::path att = anno / "att" / (name + ".txt");
                     if (fs::is_regular_file(att)) seq.attributes = read_attribute_vector(att);
                     return seq;
                   }});
  }
  return out;
}

}  // namespace ilnet::formats
