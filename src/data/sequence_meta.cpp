#include "sequence_meta.hpp"

#include <cmath>
#include <fstream>
#include <iterator>

#include "ilnet/error.hpp"
#include "text.hpp"

namespace ilnet {

namespace {

std::string prefix(const std::string& where) { return where.empty() ? std::string() : where + ": "; }

// The value as the file wrote it, shortened for a one-line message. Lists and
// objects are only named: dump() recurses, and a file may nest them deeply.
std::string shown(const nlohmann::json& v) {
  if (v.is_array()) return "a list";
  if (v.is_object()) return "an object";
  std::string s = v.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

// An integral JSON number (1 or 1.0, not 1.5 or "1") in [lo, hi].
long integer_field(const nlohmann::json& j, const char* key, long lo, long hi, const std::filesystem::path& file,
                   const std::string& where) {
  const nlohmann::json& v = j.at(key);
  bool ok = false;
  long value = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    ok = u <= std::uint64_t(hi);
    value = ok ? long(u) : 0;
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    ok = i >= lo && i <= hi;
    value = ok ? long(i) : 0;
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    ok = std::isfinite(d) && d == std::floor(d) && d >= double(lo) && d <= double(hi);
    value = ok ? long(d) : 0;
  }
  if (!ok || value < lo)
    fail(file, prefix(where) + key + " must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                   ", got " + shown(v));
  return value;
}

// What is wrong with an attribute code; empty when nothing.
std::string attribute_problem(const std::string& name) {
  if (name.empty()) return "empty attribute name";
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f || c == '/')
      return "attribute name " + shown(nlohmann::json(name)) +
             " contains a control character or '/' (names become plot file names)";
  return {};
}

void check_attribute_name(const std::string& name, const std::filesystem::path& file, const std::string& where) {
  const std::string problem = attribute_problem(name);
  if (!problem.empty()) fail(file, prefix(where) + problem);
}

}  // namespace

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("invalid JSON: ") + e.what());
  }
}

SequenceMeta meta_from_json(const nlohmann::json& j, const std::filesystem::path& file, const std::string& where) {
  SequenceMeta meta;
  if (!j.is_object()) fail(file, prefix(where) + "expected a JSON object of sequence metadata, got " + shown(j));
  if (j.contains("startFrame")) meta.start_frame = integer_field(j, "startFrame", 1, kMaxFrameNumber, file, where);
  if (j.contains("endFrame")) meta.end_frame = integer_field(j, "endFrame", 1, kMaxFrameNumber, file, where);
  if (j.contains("gt_skip")) meta.gt_skip = integer_field(j, "gt_skip", 0, kMaxFrameNumber, file, where);
  if (meta.start_frame && meta.end_frame && *meta.end_frame < *meta.start_frame)
    fail(file, prefix(where) + "endFrame " + std::to_string(*meta.end_frame) + " is before startFrame " +
                   std::to_string(*meta.start_frame));
  if (j.contains("attributes")) {
    const auto& a = j.at("attributes");
    if (a.is_string()) {
      meta.attributes = split_numbers_line(a.get<std::string>());
    } else if (a.is_array()) {
      for (const auto& e : a) {
        if (!e.is_string()) fail(file, prefix(where) + "attributes must be strings, got " + shown(e));
        meta.attributes.push_back(e.get<std::string>());
      }
    } else {
      fail(file, prefix(where) + "attributes must be a string or a list of strings, got " + shown(a));
    }
    for (const auto& name : meta.attributes) check_attribute_name(name, file, where);
  }
  return meta;
}

std::vector<std::string> read_attributes_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::vector<std::string> out;
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    for (const auto& name : split_numbers_line(trim(line))) {
      const std::string problem = attribute_problem(name);
      if (!problem.empty()) fail(file, line_no, problem);
      out.push_back(name);
    }
  }
  return out;
}

}  // namespace ilnet
