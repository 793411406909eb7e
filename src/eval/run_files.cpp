#include "run_files.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/output_files.hpp"

namespace ilnet::eval {

namespace fs = std::filesystem;

RunFiles run_files(const fs::path& dir, const std::string& sequence) {
  return {dir / (sequence + ".txt"), dir / (sequence + ".stats.json")};
}

void forget_run(const RunFiles& f) {
  for (const fs::path& file : {f.stats, f.stats_part(), f.boxes, f.boxes_part()}) {
    std::error_code ec;
    fs::remove(file, ec);
    if (ec) fail(file, "cannot be removed before the run is redone: " + ec.message());
  }
}

void commit_run(const RunFiles& f) {
  for (const auto& [from, to] : {std::pair{f.boxes_part(), f.boxes}, std::pair{f.stats_part(), f.stats}}) {
    std::error_code ec;
    if (!fs::exists(from, ec)) continue;  // e.g. a run that failed before writing a box
    fs::rename(from, to, ec);
    if (ec) fail(to, "cannot be written (renaming " + from.filename().string() + "): " + ec.message());
  }
}

void write_failed_run(const RunFiles& f, const std::string& tracker, const std::string& input, std::uint64_t seed,
                      const std::string& error) {
  const nlohmann::json summary = {{"frames", 0},         {"fps", nullptr},      {"first_frame_s", 0},
                                  {"tracking_s", 0},     {"lost_frames", 0},    {"reacquisitions", 0},
                                  {"peak_rss_mb", 0},    {"stage_s", nlohmann::json::object()}};
  const nlohmann::json j = {{"tracker", tracker}, {"input", input},     {"seed", seed},
                            {"summary", summary}, {"per_frame", nlohmann::json::array()}, {"error", error}};
  write_text_file(f.stats_part(), j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

namespace {

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception&) {
    fail(file, "is not valid JSON (a stats file of an interrupted copy?)");
  }
}

double number_at(const nlohmann::json& j, const char* key, const fs::path& file) {
  if (!j.contains(key) || !j.at(key).is_number()) fail(file, std::string("no number \"") + key + "\" in the summary");
  return j.at(key).get<double>();
}

}  // namespace

StoredRun read_run(const fs::path& stats) {
  std::error_code ec;
  if (!fs::exists(stats, ec)) fail(stats, "missing: the run was not written");
  const nlohmann::json j = read_json(stats);
  if (!j.is_object() || !j.contains("summary") || !j.at("summary").is_object() || !j.contains("per_frame") ||
      !j.at("per_frame").is_array())
    fail(stats, "is not a stats file of ilnet (no summary or per_frame)");
  if (j.contains("interrupted")) fail(stats, "belongs to an interrupted run");
  const auto& summary = j.at("summary");
  StoredRun out;
  RunRecord& r = out.record;
  r.tracking_s = number_at(summary, "tracking_s", stats);
  r.first_frame_s = number_at(summary, "first_frame_s", stats);
  if (summary.contains("stage_s") && summary.at("stage_s").is_object())
    for (const auto& [stage, secs] : summary.at("stage_s").items())
      if (secs.is_number()) r.stage_s[stage] = secs.get<double>();
  for (const auto& f : j.at("per_frame")) {
    if (!f.is_object()) fail(stats, "per_frame holds something other than frames");
    const auto score = f.find("score");
    r.scores.push_back(score != f.end() && score->is_number() ? score->get<double>() : std::nan(""));
    const auto located = f.find("located");
    r.located.push_back(located == f.end() || !located->is_boolean() || located->get<bool>());
    const auto ms = f.find("ms");
    r.frame_s.push_back(ms != f.end() && ms->is_number() ? ms->get<double>() / 1000 : std::nan(""));
  }
  r.frames = r.scores.size();
  if (j.contains("error")) out.error = j.at("error").is_string() ? j.at("error").get<std::string>() : "failed";
  if (j.contains("seed") && j.at("seed").is_number_unsigned()) out.seed = j.at("seed").get<std::uint64_t>();
  if (j.contains("input") && j.at("input").is_string()) out.input = j.at("input").get<std::string>();
  return out;
}

bool run_complete(const RunFiles& f, std::size_t frames, std::uint64_t seed, const std::string& input) {
  try {
    const StoredRun run = read_run(f.stats);
    return run.error.empty() && run.record.frames == frames && run.seed == seed && run.input == input &&
           read_box_file(f.boxes).size() == frames;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace ilnet::eval
