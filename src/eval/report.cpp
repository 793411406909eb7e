// Dataset-level scoring, summary.json and summary.md.
#include "ilnet/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"

namespace ilnet {

namespace {

// `<dir>/<name>.txt`, matching the name without regard to case when the exact
// file is absent (published result folders are not consistent about case).
fs::path find_result_file(const fs::path& dir, const std::string& name) {
  const fs::path exact = dir / (name + ".txt");
  std::error_code ec;
  if (fs::exists(exact, ec)) return exact;
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
  };
  const std::string want = lower(name + ".txt");
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (lower(entry.path().filename().string()) == want) return entry.path();
  return exact;
}

// Text for a Markdown table cell: '|' escaped, line breaks folded.
std::string markdown_cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out;
}

double round_to(double v, int digits) {
  const double f = std::pow(10.0, digits);
  return std::round(v * f) / f;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::vector<const TrackerSummary*> by_auc(const std::vector<TrackerSummary>& trackers) {
  std::vector<const TrackerSummary*> order;
  for (const auto& t : trackers) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(), [](auto a, auto b) { return a->auc > b->auc; });
  return order;
}

std::vector<std::string> attribute_codes(const std::vector<Annotation>& annotations) {
  std::set<std::string> codes;
  for (const auto& a : annotations) codes.insert(a.attributes.begin(), a.attributes.end());
  return {codes.begin(), codes.end()};
}

// The paper's Table I: per-stage time of each tracker with stage timers, and
// ILNET's speed-up over MDNet_N when both ran.
std::string timing_table(const std::vector<TrackerSummary>& trackers) {
  std::vector<const TrackerSummary*> timed;
  for (const auto& t : trackers)
    if (!t.stage_s.empty()) timed.push_back(&t);
  if (timed.empty()) return "";
  std::stable_sort(timed.begin(), timed.end(), [](auto a, auto b) { return a->name == "mdnet" && b->name != "mdnet"; });
  const TrackerSummary* mdnet = timed.front()->name == "mdnet" ? timed.front() : nullptr;
  const TrackerSummary* ilnet = nullptr;
  for (auto* t : timed)
    if (t->name == "ilnet") ilnet = t;
  static const std::pair<const char*, const char*> rows[] = {
      {"candidate_processing", "Candidate processing (s / frame)"},
      {"training_data_processing", "Training data processing (s / frame)"},
      {"network_update", "Network update (s / frame)"},
      {"first_frame_training", "First frame training (s / sequence)"},
      {"frame_processing", "Frame processing without first frame (s / frame)"}};
  std::ostringstream md;
  md << "\n## Timing (paper Table I)\n\n| stage |";
  for (auto* t : timed) md << " " << markdown_cell(t->name) << " |";
  if (mdnet && ilnet) md << " speed-up |";
  md << "\n|---|";
  for (std::size_t i = 0; i < timed.size() + (mdnet && ilnet); ++i) md << "---|";
  md << "\n";
  for (const auto& [key, label] : rows) {
    md << "| " << label << " |";
    for (auto* t : timed) {
      const auto it = t->stage_s.find(key);
      md << " " << (it == t->stage_s.end() ? std::string("-") : fixed(it->second, 4)) << " |";
    }
    if (mdnet && ilnet) {
      const auto a = mdnet->stage_s.find(key), b = ilnet->stage_s.find(key);
      md << " "
         << (a != mdnet->stage_s.end() && b != ilnet->stage_s.end() && b->second > 0 ? fixed(a->second / b->second, 1) + "x"
                                                                                      : std::string("-"))
         << " |";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace

std::string attribute_name(const std::string& code) {
  static const std::map<std::string, std::string> names = {
      {"IV", "Illumination Variation"}, {"SV", "Scale Variation"},      {"OCC", "Occlusion"},
      {"DEF", "Deformation"},           {"MB", "Motion Blur"},          {"FM", "Fast Motion"},
      {"IPR", "In-Plane Rotation"},     {"OPR", "Out-of-Plane Rotation"}, {"OV", "Out of View"},
      {"BC", "Background Clutters"},    {"LR", "Low Resolution"}};
  const auto it = names.find(code);
  return it == names.end() ? code : it->second;
}

SeedResults score_result_files(const fs::path& dir, const std::vector<Annotation>& annotations, bool strict,
                               std::vector<std::string>& warnings) {
  SeedResults out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) fail(dir, "no such results file or folder");
  const bool single_file = !fs::is_directory(dir, ec);
  if (single_file && annotations.size() != 1)
    fail(dir, "is a file; give a folder of <Seq>.txt results to score " + std::to_string(annotations.size()) +
                  " sequences");
  for (const auto& a : annotations) {
    const fs::path file = single_file ? dir : find_result_file(dir, a.name);
    if (!fs::exists(file, ec)) fail(file, "missing result file for sequence " + a.name);
    const auto boxes = read_box_file(file);
    const std::string counts = std::to_string(boxes.size()) + " boxes, ground truth " +
                               a.groundtruth_file.string() + " has " + std::to_string(a.groundtruth.size());
    if (boxes.size() > a.groundtruth.size()) fail(file, "result longer than its ground truth: " + counts);
    if (boxes.size() < a.groundtruth.size()) {
      if (strict) fail(file, "result shorter than its ground truth: " + counts);
      warnings.push_back(file.string() + ": result shorter than its ground truth (" + counts +
                         "); the missing frames count as failures");
    }
    out.scores[a.name] = score_sequence(a.groundtruth, boxes);
  }
  return out;
}

TrackerSummary summarize(const TrackerResults& results, const std::vector<Annotation>& annotations) {
  if (results.seeds.empty()) throw Error("summarize: no results for " + results.name);
  TrackerSummary s;
  s.name = results.name;
  s.external = results.external;
  s.seeds = results.seeds.size();
  std::map<std::string, Curves> seq_curves;
  std::vector<double> seed_aucs;
  for (const auto& seed : results.seeds) {
    std::vector<Curves> curves;
    for (const auto& a : annotations) curves.push_back(seed.scores.at(a.name).curves);
    seed_aucs.push_back(average_curves(curves).auc());
  }
  double frames_total = 0, time_total = 0;
  for (const auto& a : annotations) {
    std::vector<Curves> per_seed;
    double fps_sum = 0;
    std::size_t fps_n = 0;
    for (const auto& seed : results.seeds) {
      per_seed.push_back(seed.scores.at(a.name).curves);
      const auto t = seed.timing.find(a.name);
      if (t != seed.timing.end() && t->second.frames > 1 && t->second.tracking_s > 0) {
        fps_sum += (t->second.frames - 1) / t->second.tracking_s;
        ++fps_n;
        frames_total += t->second.frames - 1;
        time_total += t->second.tracking_s;
      }
    }
    seq_curves[a.name] = average_curves(per_seed);
    SequenceSummary ss;
    ss.auc = seq_curves[a.name].auc();
    ss.precision20 = seq_curves[a.name].precision20();
    ss.frames = a.groundtruth.size();
    if (fps_n) ss.fps = fps_sum / fps_n;
    s.sequences[a.name] = ss;
  }
  std::vector<Curves> all;
  for (const auto& a : annotations) all.push_back(seq_curves[a.name]);
  s.curves = average_curves(all);
  s.auc = s.curves.auc();
  s.precision20 = s.curves.precision20();
  if (seed_aucs.size() > 1) {
    double mean = 0, var = 0;
    for (double v : seed_aucs) mean += v / seed_aucs.size();
    for (double v : seed_aucs) var += (v - mean) * (v - mean) / (seed_aucs.size() - 1);
    s.auc_std = std::sqrt(var);
  }
  if (time_total > 0) s.fps = frames_total / time_total;
  std::size_t runs = 0;
  for (const auto& seed : results.seeds)
    for (const auto& [name, t] : seed.timing) {
      (void)name;
      ++runs;
      for (const auto& [stage, secs] : t.stage_s) s.stage_s[stage] += secs;
    }
  for (auto& [stage, secs] : s.stage_s)
    secs /= stage == "first_frame_training" ? double(std::max<std::size_t>(runs, 1)) : std::max(frames_total, 1.0);
  for (const auto& code : attribute_codes(annotations)) {
    std::vector<Curves> with;
    for (const auto& a : annotations)
      if (std::count(a.attributes.begin(), a.attributes.end(), code)) with.push_back(seq_curves[a.name]);
    s.attributes[code] = average_curves(with);
  }
  return s;
}

std::string summary_json(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations,
                         const std::vector<FailedRun>& failed) {
  nlohmann::json j;
  j["protocol"] = "OTB one-pass evaluation (OPE): pixel-inclusive overlap, success thresholds 0:0.05:1, "
                  "precision thresholds 0..50 px";
  nlohmann::json seqs = nlohmann::json::array();
  for (const auto& a : annotations) seqs.push_back(a.name);
  j["sequences"] = seqs;
  nlohmann::json jt = nlohmann::json::object();
  for (const auto& t : trackers) {
    nlohmann::json e;
    e["auc"] = round_to(t.auc, 6);
    e["precision20"] = round_to(t.precision20, 6);
    e["auc_std"] = round_to(t.auc_std, 6);
    e["fps"] = t.fps ? nlohmann::json(round_to(*t.fps, 3)) : nlohmann::json(nullptr);
    e["seeds"] = t.seeds;
    e["external"] = t.external;
    e["success_curve"] = t.curves.success;
    e["precision_curve"] = t.curves.precision;
    nlohmann::json js = nlohmann::json::object();
    for (const auto& [name, ss] : t.sequences)
      js[name] = {{"auc", round_to(ss.auc, 6)},
                  {"precision20", round_to(ss.precision20, 6)},
                  {"frames", ss.frames},
                  {"fps", ss.fps ? nlohmann::json(round_to(*ss.fps, 3)) : nlohmann::json(nullptr)}};
    e["sequences"] = js;
    nlohmann::json ja = nlohmann::json::object();
    for (const auto& [code, c] : t.attributes)
      ja[code] = {{"name", attribute_name(code)}, {"auc", round_to(c.auc(), 6)}, {"precision20", round_to(c.precision20(), 6)}};
    e["attributes"] = ja;
    if (!t.stage_s.empty()) e["stage_s"] = t.stage_s;
    jt[t.name] = e;
  }
  j["trackers"] = jt;
  if (!failed.empty()) {
    nlohmann::json jf = nlohmann::json::array();
    for (const auto& f : failed)
      jf.push_back({{"tracker", f.tracker}, {"sequence", f.sequence}, {"seed", f.seed}, {"error", f.error}});
    j["failed_runs"] = jf;
  }
  // Names and paths need not be UTF-8: invalid bytes become U+FFFD instead of an exception.
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string summary_markdown(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations,
                             const std::vector<FailedRun>& failed) {
  std::ostringstream md;
  const auto order = by_auc(trackers);
  md << "# OTB one-pass evaluation\n\n" << annotations.size() << " sequence(s). AUC: area under the success curve "
     << "(21 overlap thresholds); P@20: precision at 20 px; fps: frames 2..N over their tracking time.\n\n";
  if (!failed.empty()) {
    md << "**" << failed.size() << " run(s) failed**; the frames they did not track count as failures:\n\n"
       << "| tracker | sequence | seed | error |\n|---|---|---|---|\n";
    for (const auto& f : failed)
      md << "| " << markdown_cell(f.tracker) << " | " << markdown_cell(f.sequence) << " | " << f.seed << " | "
         << markdown_cell(f.error) << " |\n";
    md << "\n";
  }
  md << "| tracker | AUC | AUC std | P@20 | fps | seeds |\n|---|---|---|---|---|---|\n";
  for (const auto* t : order)
    md << "| " << markdown_cell(t->name) << (t->external ? " (published)" : "") << " | " << fixed(t->auc, 3) << " | "
       << fixed(t->auc_std, 3) << " | " << fixed(t->precision20, 3) << " | "
       << (t->fps ? fixed(*t->fps, 1) : std::string("-")) << " | " << t->seeds << " |\n";
  md << "\n## Per sequence (AUC / P@20)\n\n| sequence | frames |";
  for (const auto* t : order) md << " " << markdown_cell(t->name) << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < order.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& a : annotations) {
    md << "| " << markdown_cell(a.name) << " | " << a.groundtruth.size() << " |";
    for (const auto* t : order) {
      const auto& ss = t->sequences.at(a.name);
      md << " " << fixed(ss.auc, 3) << " / " << fixed(ss.precision20, 3) << " |";
    }
    md << "\n";
  }
  md << timing_table(trackers);
  const auto codes = attribute_codes(annotations);
  if (!codes.empty()) {
    md << "\n## Per attribute (AUC)\n\n| attribute | sequences |";
    for (const auto* t : order) md << " " << markdown_cell(t->name) << " |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < order.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& code : codes) {
      const auto n = std::count_if(annotations.begin(), annotations.end(), [&](const Annotation& a) {
        return std::count(a.attributes.begin(), a.attributes.end(), code) > 0;
      });
      md << "| " << markdown_cell(attribute_name(code)) << " (" << markdown_cell(code) << ") | " << n << " |";
      for (const auto* t : order) md << " " << fixed(t->attributes.at(code).auc(), 3) << " |";
      md << "\n";
    }
  }
  return md.str();
}

}  // namespace ilnet
