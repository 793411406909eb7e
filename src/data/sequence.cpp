// OTB sequences, image folders, videos and datasets.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <regex>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "data/video_file.hpp"
#include "formats.hpp"
#include "frame_files.hpp"
#include "sequence_meta.hpp"
#include "text.hpp"

namespace fs = std::filesystem;

namespace ilnet {

namespace {

const char* const kGroundtruthName = "groundtruth_rect.txt";

// otb_meta.json, else attrs.txt, else nothing.
SequenceMeta read_sequence_meta(const fs::path& dir) {
  const fs::path meta_file = dir / "otb_meta.json";
  if (fs::exists(meta_file)) return meta_from_json(read_json_file(meta_file), meta_file);
  SequenceMeta meta;
  const fs::path attrs = dir / "attrs.txt";
  if (fs::exists(attrs)) meta.attributes = read_attributes_file(attrs);
  return meta;
}

// Applies gt_skip and cuts the ground truth to `frames` boxes.
std::vector<Box> cut_groundtruth(std::vector<Box> gt, const fs::path& file, long skip, std::size_t frames) {
  if (std::size_t(skip) >= gt.size()) fail(file, "gt_skip " + std::to_string(skip) + " leaves no boxes");
  gt.erase(gt.begin(), gt.begin() + skip);
  if (gt.size() < frames)
    fail(file, "has " + std::to_string(gt.size()) + " boxes for " + std::to_string(frames) + " frames");
  gt.resize(frames);
  return gt;
}

// The ground-truth files of a sequence folder: {name suffix, file name}.
std::vector<std::pair<std::string, std::string>> groundtruth_files(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  std::error_code ec;
  if (fs::exists(dir / kGroundtruthName, ec)) out.push_back({"", kGroundtruthName});
  static const std::regex numbered(R"(groundtruth_rect\.(\d+)\.txt)");
  std::vector<std::pair<std::string, std::string>> numbered_files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string fname = entry.path().filename().string();
    if (std::regex_match(fname, m, numbered)) numbered_files.push_back({"-" + m[1].str(), fname});
  }
  std::sort(numbered_files.begin(), numbered_files.end(),
            [](const auto& a, const auto& b) { return natural_less(a.second, b.second); });
  if (out.empty()) out = numbered_files;
  return out;
}

}  // namespace

bool is_otb_sequence(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && !groundtruth_files(dir).empty();
}

Sequence load_otb_sequence(const fs::path& dir, const std::string& groundtruth_name, const std::string& name) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such sequence folder");
  const fs::path img_dir = dir / "img";
  if (!fs::is_directory(img_dir, ec)) fail(img_dir, "no such folder (an OTB sequence keeps its frames in img/)");
  const SequenceMeta meta = read_sequence_meta(dir);

  const auto numbered = numbered_images(img_dir, "OTB frames are img/0001.jpg, ...");
  const long start = meta.start_frame.value_or(numbered.begin()->first);
  const long end = meta.end_frame.value_or(numbered.rbegin()->first);
  if (end < start)  // only one of startFrame / endFrame given, beyond the frames
    fail(dir / "otb_meta.json", (meta.start_frame ? "startFrame " + std::to_string(start) + " is after the last frame "
                                                  : "endFrame " + std::to_string(end) + " is before the first frame ") +
                                    std::to_string(meta.start_frame ? numbered.rbegin()->first : numbered.begin()->first) +
                                    " in " + img_dir.string());

  Sequence seq;
  seq.name = name.empty() ? dir.filename().string() : name;
  seq.root = dir;
  seq.start_frame = int(start);
  seq.attributes = meta.attributes;
  seq.frames = frame_range(numbered, img_dir, start, end);
  seq.groundtruth_file = dir / groundtruth_name;
  seq.groundtruth = cut_groundtruth(read_box_file(seq.groundtruth_file), seq.groundtruth_file, meta.gt_skip,
                                    seq.frames.size());
  return seq;
}

Sequence load_image_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such folder");
  auto images = list_images(dir);
  if (images.empty()) fail(dir, "contains no images (.jpg, .png, .bmp, ...)");
  std::sort(images.begin(), images.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  Sequence seq;
  seq.name = dir.filename().string();
  seq.root = dir;
  seq.frames = std::move(images);
  return seq;
}

Sequence load_video(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such video file");
  if (!fs::is_regular_file(file, ec)) fail(file, "is not a regular file");
  if (!open_video_file(file).isOpened()) fail(file, "cannot be opened as a video");
  Sequence seq;
  seq.name = file.stem().string();
  seq.root = file.parent_path();
  seq.video = file;
  return seq;
}

// A symbolic link stored as a small file holding its target's path, as git
// checks links out where it may not make them (core.symlinks false, archives
// unpacked without links): the folder it names, if it names one.
static std::optional<fs::path> link_file_target(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) > 1024 || ec) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.empty()) return std::nullopt;
  for (unsigned char c : text)
    if (c < 0x20 || c == 0x7f) return std::nullopt;
  const fs::path target = fs::path(text).is_absolute() ? fs::path(text) : file.parent_path() / text;
  if (!fs::is_directory(target, ec)) return std::nullopt;
  return target;
}

Sequence load_input(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file or folder");
  if (fs::is_directory(path, ec)) {
    const auto gts = groundtruth_files(path);
    if (!gts.empty()) {
      std::string name = path.filename().string() + gts.front().first;
      return load_otb_sequence(path, gts.front().second, name);
    }
    if (fs::is_directory(path / "img", ec)) return load_image_folder(path / "img");
    return load_image_folder(path);
  }
  if (const auto target = link_file_target(path)) return load_input(*target);
  return load_video(path);
}

namespace formats {

std::vector<DatasetEntry> otb_entries(const fs::path& dir) {
  std::vector<DatasetEntry> out;
  const auto add = [&](const std::string& name, const fs::path& folder, const std::string& file) {
    out.push_back({name, [=] { return load_otb_sequence(folder, file, name); }});
  };
  if (is_otb_sequence(dir)) {
    for (const auto& [suffix, file] : groundtruth_files(dir)) add(dir.filename().string() + suffix, dir, file);
    return out;
  }
  // (entry name, folder): folders, links to folders and link files.
  std::vector<std::pair<std::string, fs::path>> subdirs;
  for (const auto& entry : list_folder(dir)) {
    if (is_folder(entry)) subdirs.push_back({entry.path().filename().string(), entry.path()});
    else if (auto target = link_file_target(entry.path())) subdirs.push_back({entry.path().filename().string(), *target});
  }
  std::sort(subdirs.begin(), subdirs.end());
  for (const auto& [entry_name, sub] : subdirs)
    for (const auto& [suffix, file] : groundtruth_files(sub)) add(entry_name + suffix, sub, file);
  return out;
}

bool is_otb(const fs::path& dir) { return !otb_entries(dir).empty(); }

}  // namespace formats

std::vector<Annotation> load_annotations(const fs::path& dir, const std::vector<std::string>& only, DatasetFormat format) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such dataset folder");
  std::vector<Annotation> out;
  const fs::path toolkit_gt = dir / "groundtruth";
  if ((format == DatasetFormat::kAuto || format == DatasetFormat::kOtb) && fs::is_directory(toolkit_gt, ec)) {
    // Toolkit layout: groundtruth/<Seq>/groundtruth_rect.txt plus one *meta*.json.
    nlohmann::json meta_all = nlohmann::json::object();
    fs::path meta_file;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string fname = entry.path().filename().string();
      if (entry.is_regular_file() && fname.find("meta") != std::string::npos && entry.path().extension() == ".json")
        meta_file = entry.path();
    }
    if (!meta_file.empty()) meta_all = read_json_file(meta_file);
    if (!meta_all.is_object()) fail(meta_file, "expected a JSON object of sequence name -> metadata");
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(toolkit_gt, ec))
      if (entry.is_directory() && fs::exists(entry.path() / kGroundtruthName)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    if (names.empty()) fail(toolkit_gt, "contains no <Seq>/groundtruth_rect.txt");
    formats::keep_only(names, only, dir);
    for (const auto& name : names) {
      Annotation a;
      a.name = name;
      a.groundtruth_file = toolkit_gt / name / kGroundtruthName;
      auto gt = read_box_file(a.groundtruth_file);
      SequenceMeta meta;
      if (meta_all.contains(name)) meta = meta_from_json(meta_all.at(name), meta_file, name);
      std::size_t frames = gt.size() - std::min<std::size_t>(gt.size(), std::size_t(meta.gt_skip));
      if (meta.start_frame && meta.end_frame) frames = std::size_t(*meta.end_frame - *meta.start_frame + 1);
      a.groundtruth = cut_groundtruth(std::move(gt), a.groundtruth_file, meta.gt_skip, frames);
      a.attributes = meta.attributes;
      out.push_back(std::move(a));
    }
    return out;
  }
  for (const auto& seq : load_dataset(dir, only, format)) out.push_back(annotation_of(seq));
  return out;
}

}  // namespace ilnet
