// Dataset layouts: their names, detection, and the one entry point that
// reads any of them.
#include <algorithm>
#include <set>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "formats.hpp"

namespace fs = std::filesystem;

namespace ilnet {

namespace {

struct FormatInfo {
  DatasetFormat format;
  const char* name;
  bool (*matches)(const fs::path&);
  std::vector<formats::DatasetEntry> (*entries)(const fs::path&);
  const char* layout;  // for messages: what a folder of this format holds
};

// In the order detection tries them: the layouts with distinctive folders
// (anno/ + data_seq/, anno/ + frames/) before those told apart by files.
const FormatInfo kFormats[] = {
    {DatasetFormat::kOtb, "otb", formats::is_otb, formats::otb_entries, "<Seq>/img/0001.jpg and <Seq>/groundtruth_rect.txt"},
    {DatasetFormat::kUav123, "uav123", formats::is_uav123, formats::uav123_entries,
     "data_seq/UAV123/<seq>/000001.jpg and anno/UAV123/<seq>.txt"},
    {DatasetFormat::kTrackingNet, "trackingnet", formats::is_trackingnet, formats::trackingnet_entries,
     "frames/<seq>/0.jpg and anno/<seq>.txt"},
    {DatasetFormat::kGot10k, "got10k", formats::is_got10k, formats::got10k_entries,
     "<seq>/00000001.jpg, <seq>/groundtruth.txt and <seq>/absence.label"},
    {DatasetFormat::kLasot, "lasot", formats::is_lasot, formats::lasot_entries,
     "<class>/<class>-<n>/img/00000001.jpg, groundtruth.txt and full_occlusion.txt"},
    {DatasetFormat::kVot, "vot", formats::is_vot, formats::vot_entries,
     "<seq>/color/00000001.jpg (or <seq>/00000001.jpg) and <seq>/groundtruth.txt"},
};

const FormatInfo& info_of(DatasetFormat format) {
  for (const auto& f : kFormats)
    if (f.format == format) return f;
  throw Error("dataset format: not a concrete format");
}

}  // namespace

std::string format_name(DatasetFormat format) {
  return format == DatasetFormat::kAuto ? "auto" : info_of(format).name;
}

DatasetFormat parse_dataset_format(const std::string& name) {
  if (name == "auto") return DatasetFormat::kAuto;
  std::string names = "auto";
  for (const auto& f : kFormats) {
    if (name == f.name) return f.format;
    names += std::string(", ") + f.name;
  }
  throw Error("--format: unknown dataset format '" + name + "' (known: " + names + ")");
}

DatasetFormat detect_dataset_format(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such dataset folder");
  for (const auto& f : kFormats)
    if (f.matches(dir)) return f.format;
  std::string known;
  for (const auto& f : kFormats) known += std::string(known.empty() ? "" : "; ") + f.name + ": " + f.layout;
  fail(dir, "is no dataset layout ilnet knows (" + known + "); name it with --format");
}

Annotation annotation_of(const Sequence& s) {
  return {s.name, s.groundtruth, s.groundtruth_file, s.attributes, s.format, s.absent, s.scored, s.width, s.height};
}

std::vector<Sequence> load_dataset(const fs::path& dir, const std::vector<std::string>& only, DatasetFormat format) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such dataset folder");
  if (format == DatasetFormat::kAuto) format = detect_dataset_format(dir);
  const FormatInfo& info = info_of(format);
  auto entries = info.entries(dir);
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto& e : entries) {
    if (!seen.insert(e.name).second) fail(dir, "holds two sequences named '" + e.name + "'");
    names.push_back(e.name);
  }
  if (names.empty()) fail(dir, std::string("contains no ") + info.name + " sequences (" + info.layout + ")");
  formats::keep_only(names, only, dir);
  std::vector<Sequence> out;
  for (const auto& name : names) {
    const auto e = std::find_if(entries.begin(), entries.end(), [&](const auto& x) { return x.name == name; });
    Sequence seq = e->load();
    seq.format = format;
    out.push_back(std::move(seq));
  }
  return out;
}

}  // namespace ilnet
