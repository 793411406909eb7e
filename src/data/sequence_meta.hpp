#pragma once
// Sequence metadata: otb_meta.json, the toolkit's *meta*.json entries and
// attrs.txt (internal). Every field is checked, so that what reaches frame
// numbering, file names and plot scripts is sane.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ilnet {

// Frame numbers and gt_skip above this are refused as absurd.
constexpr long kMaxFrameNumber = 10'000'000;

struct SequenceMeta {
  std::optional<long> start_frame, end_frame;  // 1 <= start <= end <= kMaxFrameNumber
  long gt_skip = 0;                             // 0 <= gt_skip <= kMaxFrameNumber
  std::vector<std::string> attributes;          // non-empty, no control characters or '/'
};

// Parses a JSON file. Throws ilnet::Error naming the file.
nlohmann::json read_json_file(const std::filesystem::path& file);

// One sequence's metadata (startFrame, endFrame, gt_skip, attributes). `where`
// names the entry inside `file` in messages ("" for otb_meta.json, the sequence
// name for a toolkit meta file). Throws ilnet::Error naming the file and field.
SequenceMeta meta_from_json(const nlohmann::json& j, const std::filesystem::path& file, const std::string& where = "");

// attrs.txt: attribute codes separated by commas, semicolons, white space or
// line breaks. Throws ilnet::Error naming the file.
std::vector<std::string> read_attributes_file(const std::filesystem::path& file);

}  // namespace ilnet
