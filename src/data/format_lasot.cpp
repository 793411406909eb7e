// LaSOT as its archives unpack: <class>/<class>-<n>/img/00000001.jpg,
// groundtruth.txt, full_occlusion.txt and out_of_view.txt (a line of 0/1
// flags each); testing_set.txt, where present, is the test split's list.
#include <set>

#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

namespace {

bool is_lasot_sequence(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "groundtruth.txt", ec) && fs::is_regular_file(dir / "full_occlusion.txt", ec);
}

Sequence load_lasot_sequence(const fs::path& dir) {
  Sequence seq;
  seq.name = dir.filename().string();
  seq.root = dir;
  seq.frames = contiguous_frames(dir / "img", "LaSOT frames are img/00000001.jpg, ...");
  read_sequence_groundtruth(seq, dir / "groundtruth.txt", false);
  mark_absent(seq, read_labels(dir / "full_occlusion.txt", seq.frames.size(), 1));
  std::error_code ec;
  if (fs::exists(dir / "out_of_view.txt", ec)) mark_absent(seq, read_labels(dir / "out_of_view.txt", seq.frames.size(), 1));
  return seq;
}

}  // namespace

bool is_lasot(const fs::path& dir) {
  for (const auto& category : subfolders(dir))
    if (any_subfolder(category, is_lasot_sequence)) return true;
  return false;
}

std::vector<DatasetEntry> lasot_entries(const fs::path& dir) {
  std::vector<DatasetEntry> out;
  for (const auto& category : subfolders(dir))
    for (const auto& seq : subfolders(category))
      if (is_lasot_sequence(seq)) out.push_back({seq.filename().string(), [seq] { return load_lasot_sequence(seq); }});
  const fs::path split = dir / "testing_set.txt";
  std::error_code ec;
  if (!fs::is_regular_file(split, ec)) return out;
  const auto names = read_name_list(split);
  const std::set<std::string> wanted(names.begin(), names.end());
  std::vector<DatasetEntry> listed;
  std::set<std::string> found;
  for (auto& e : out)
    if (wanted.count(e.name)) found.insert(e.name), listed.push_back(std::move(e));
  for (const auto& name : names)
    if (!found.count(name)) fail(split, "names '" + name + "', which is no sequence of " + dir.string());
  return listed;
}

}  // namespace ilnet::formats
