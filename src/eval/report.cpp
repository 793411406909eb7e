// Dataset-level scoring, summary.json and summary.md.
#include "ilnet/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "ilnet/tracker.hpp"

namespace fs = std::filesystem;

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

nlohmann::json number_or_null(const std::optional<double>& v, int digits) {
  return v ? nlohmann::json(round_to(*v, digits)) : nlohmann::json(nullptr);
}

std::string protocol_text(Protocol p) {
  switch (p) {
    case Protocol::kPysot:
      return "pysot-toolkit one-pass evaluation (LaSOT, TrackingNet): absent frames left out of the counts, kept in the "
             "denominator; continuous overlap, success thresholds 0:0.05:1, precision thresholds 0..50 px, normalised "
             "precision thresholds 0:0.01:0.5 (AUC over [0, 0.5])";
    case Protocol::kGot10k:
      return "got10k-toolkit: AO and SR@0.5/0.75 over frames 2..N with the target visible, all sequences pooled; the "
             "curves by pysot-toolkit's rules";
    default:
      return "OTB one-pass evaluation (OPE): pixel-inclusive overlap, success thresholds 0:0.05:1, precision "
             "thresholds 0..50 px";
  }
}

std::vector<const TrackerSummary*> by_auc(const std::vector<TrackerSummary>& trackers) {
  std::vector<const TrackerSummary*> order;
  for (const auto& t : trackers) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(), [](auto a, auto b) { return a->auc > b->auc; });
  return order;
}

// The registered baseline of a tracker (TrackerInfo::baseline); none for
// names the factory does not know (external results, renamed folders).
std::string baseline_of(const std::string& tracker) {
  for (const auto& name : tracker_names())
    if (name == tracker) return tracker_info(name).baseline;
  return "";
}

// The paper's Table I: per-stage time of each tracker with stage timers, and
// the speed-up of the first tracker whose registered baseline also ran over
// that baseline (ILNET over MDNet_N), the baseline's column first.
std::string timing_table(const std::vector<TrackerSummary>& trackers) {
  std::vector<const TrackerSummary*> timed;
  for (const auto& t : trackers)
    if (!t.stage_s.empty()) timed.push_back(&t);
  if (timed.empty()) return "";
  const TrackerSummary *compared = nullptr, *base = nullptr;  // a tracker and the baseline it is set against
  for (auto* t : timed) {
    const std::string baseline = baseline_of(t->name);
    for (auto* b : timed)
      if (!compared && !baseline.empty() && b->name == baseline) compared = t, base = b;
  }
  if (base) std::stable_partition(timed.begin(), timed.end(), [&](auto t) { return t == base; });
  static const std::pair<const char*, const char*> rows[] = {
      {stage::kCandidates, "Candidate processing (s / frame)"},
      {stage::kTrainingData, "Training data processing (s / frame)"},
      {stage::kUpdate, "Network update (s / frame)"},
      {stage::kFirstFrame, "First frame training (s / sequence)"},
      {stage::kFirstFrameTrainingData, "- its training data: features of the samples (s / sequence)"},
      {stage::kFirstFrameObjectHead, "- its object head's SGD (s / sequence)"},
      {stage::kFirstFrameLocalisationHead, "- its localisation head's SGD (s / sequence)"},
      {stage::kFirstFrameBoxRegression, "- its box regressor (s / sequence)"},
      {stage::kFrames, "Frame processing without first frame (s / frame)"},
      {stage::kScaleFilter, "- of which the scale filter (s / frame)"}};
  std::ostringstream md;
  md << "\n## Timing (paper Table I)\n\n| stage |";
  for (auto* t : timed) md << " " << markdown_cell(t->name) << " |";
  if (base && compared) md << " speed-up |";
  md << "\n|---|";
  for (std::size_t i = 0; i < timed.size() + (base && compared); ++i) md << "---|";
  md << "\n";
  for (const auto& [key, label] : rows) {
    if (std::none_of(timed.begin(), timed.end(), [&](auto t) { return t->stage_s.count(key) > 0; })) continue;
    md << "| " << label << " |";
    for (auto* t : timed) {
      const auto it = t->stage_s.find(key);
      md << " " << (it == t->stage_s.end() ? std::string("-") : fixed(it->second, 4)) << " |";
    }
    if (base && compared) {
      const auto a = base->stage_s.find(key), b = compared->stage_s.find(key);
      md << " "
         << (a != base->stage_s.end() && b != compared->stage_s.end() && b->second > 0 ? fixed(a->second / b->second, 1) + "x"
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
      {"BC", "Background Clutters"},    {"LR", "Low Resolution"},
      // UAV123's own
      {"ARC", "Aspect Ratio Change"},   {"FOC", "Full Occlusion"},      {"POC", "Partial Occlusion"},
      {"VC", "Viewpoint Change"},       {"CM", "Camera Motion"},        {"SOB", "Similar Object"}};
  const auto it = names.find(code);
  return it == names.end() ? code : it->second;
}

std::map<std::string, std::vector<Box>> read_result_files(const fs::path& dir,
                                                          const std::vector<Annotation>& annotations, bool strict,
                                                          std::vector<std::string>& warnings) {
  std::map<std::string, std::vector<Box>> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) fail(dir, "no such results file or folder");
  const bool single_file = !fs::is_directory(dir, ec);
  if (single_file && annotations.size() != 1)
    fail(dir, "is a file; give a folder of <Seq>.txt results to score " + std::to_string(annotations.size()) +
                  " sequences");
  std::vector<std::string> missing;
  for (const auto& a : annotations) {
    if (!a.scored) continue;
    const fs::path file = single_file ? dir : find_result_file(dir, a.name);
    if (!fs::exists(file, ec)) {
      if (strict || single_file) fail(file, "missing result file for sequence " + a.name);
      missing.push_back(file.string());
      continue;
    }
    auto boxes = read_box_file(file);
    const std::string counts = std::to_string(boxes.size()) + " boxes, ground truth " +
                               a.groundtruth_file.string() + " has " + std::to_string(a.groundtruth.size());
    if (boxes.size() > a.groundtruth.size()) fail(file, "result longer than its ground truth: " + counts);
    if (boxes.size() < a.groundtruth.size()) {
      if (strict) fail(file, "result shorter than its ground truth: " + counts);
      warnings.push_back(file.string() + ": result shorter than its ground truth (" + counts +
                         "); the missing frames count as failures");
    }
    out[a.name] = std::move(boxes);
  }
  if (out.empty() && missing.empty())
    fail(dir, "cannot be scored: the dataset gives the first frame's box only (a test split its server scores)");
  if (out.empty()) fail(missing.front(), "missing result file for sequence " + annotations.front().name);
  for (const auto& file : missing)
    warnings.push_back(file + ": missing; these results are scored on the sequences they have");
  return out;
}

SeedResults score_result_files(const fs::path& dir, const std::vector<Annotation>& annotations, bool strict,
                               std::vector<std::string>& warnings) {
  SeedResults out;
  const auto boxes = read_result_files(dir, annotations, strict, warnings);
  for (const auto& a : annotations) {
    const auto it = boxes.find(a.name);
    if (it != boxes.end()) out.scores[a.name] = score_sequence(a.groundtruth, it->second, scoring_rules(a));
  }
  return out;
}

std::string summary_json(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations,
                         const std::vector<FailedRun>& failed) {
  nlohmann::json j;
  const Protocol protocol = dataset_protocol(annotations);
  j["protocol"] = protocol_text(protocol);
  j["dataset_format"] = annotations.empty() ? "otb" : format_name(annotations.front().format);
  nlohmann::json seqs = nlohmann::json::array(), unscored = nlohmann::json::array();
  for (const auto& a : annotations) {
    seqs.push_back(a.name);
    if (!a.scored) unscored.push_back(a.name);
  }
  j["sequences"] = seqs;
  if (!unscored.empty()) j["unscored_sequences"] = unscored;
  nlohmann::json jt = nlohmann::json::object();
  for (const auto& t : trackers) {
    nlohmann::json e;
    e["scored"] = t.scored;
    e["auc"] = round_to(t.auc, 6);
    if (protocol == Protocol::kPysot) {
      e["norm_precision_auc"] = round_to(t.norm_precision_auc, 6);
      e["norm_precision_curve"] = t.curves.norm_precision;
    }
    if (t.got10k)
      e["got10k"] = {{"ao", round_to(t.got10k->ao, 6)}, {"sr50", round_to(t.got10k->sr50, 6)},
                     {"sr75", round_to(t.got10k->sr75, 6)}, {"frames", t.got10k->frames}};
    e["precision20"] = round_to(t.precision20, 6);
    e["auc_std"] = round_to(t.auc_std, 6);
    e["fps"] = number_or_null(t.fps, 3);
    e["sequence_seed_std"] = round_to(t.sequence_seed_std, 6);
    e["lost_frames"] = number_or_null(t.lost_frames, 2);
    e["reacquisitions"] = number_or_null(t.reacquisitions, 2);
    e["confidence_roc_auc"] = number_or_null(t.confidence_roc_auc, 6);
    e["located_on_target"] = number_or_null(t.located_on_target, 6);
    e["lost_off_target"] = number_or_null(t.lost_off_target, 6);
    if (!t.missing_sequences.empty()) e["missing_sequences"] = t.missing_sequences;
    e["seeds"] = t.seeds;
    e["external"] = t.external;
    e["success_curve"] = t.curves.success;
    e["precision_curve"] = t.curves.precision;
    nlohmann::json js = nlohmann::json::object();
    for (const auto& [name, ss] : t.sequences) {
      nlohmann::json failures = nlohmann::json::array();
      for (const auto& f : ss.first_failure)
        failures.push_back({{"frame", f.frame ? nlohmann::json(f.frame) : nlohmann::json(nullptr)},
                            {"score", number_or_null(f.score, 6)}});
      js[name] = {{"scored", ss.scored},
                  {"auc", round_to(ss.auc, 6)},
                  {"precision20", round_to(ss.precision20, 6)},
                  {"auc_seed_std", round_to(ss.auc_seed_std, 6)},
                  {"frames", ss.frames},
                  {"fps", number_or_null(ss.fps, 3)},
                  {"lost_frames", number_or_null(ss.lost_frames, 2)},
                  {"reacquisitions", number_or_null(ss.reacquisitions, 2)},
                  {"first_failure", failures}};
      if (protocol == Protocol::kPysot) js[name]["norm_precision_auc"] = round_to(ss.norm_precision_auc, 6);
      if (ss.ao) js[name]["ao"] = round_to(*ss.ao, 6);
    }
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
  auto optional = [](const std::optional<double>& v, int digits) { return v ? fixed(*v, digits) : std::string("-"); };
  auto header = [&](const std::string& first, const std::string& second,
                    const std::vector<const TrackerSummary*>& columns) {
    md << "| " << first << " | " << second << " |";
    for (const auto* t : columns) md << " " << markdown_cell(t->name) << " |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
    md << "\n";
  };
  const Protocol protocol = dataset_protocol(annotations);
  const std::size_t unscored = std::size_t(std::count_if(annotations.begin(), annotations.end(), [](const Annotation& a) { return !a.scored; }));
  md << "# " << (protocol == Protocol::kOtb ? "OTB one-pass evaluation" : protocol == Protocol::kPysot ? "One-pass evaluation (pysot-toolkit rules)" : "GOT-10k evaluation")
     << "\n\nScoring: " << protocol_text(protocol) << ".\n\n";
  if (unscored)
    md << "**" << unscored << " of " << annotations.size() << " sequence(s) have the first frame's box only** (a test "
       << "split): they are not scored here, only timed; submit the exported results to the benchmark's server.\n\n";
  md << annotations.size() << " sequence(s). AUC: area under the success curve "
     << "(21 overlap thresholds); P@20: precision at 20 px; AUC std: over the seeds' dataset AUCs; seq. std: "
     << "the sequences' AUC std over the seeds, averaged; fps: frames 2..N over their tracking time; lost: frames "
     << "flagged lost (a seed's sum over the set, mean over seeds) and, in brackets, how often a located frame followed a "
     << "lost one (re-acquired); ROC AUC: how well the per-frame score tells "
     << "frames on the target (overlap > 0) from frames off it; located/lost: the fractions of each the `located` "
     << "flag gets right.\n\n";
  if (!failed.empty()) {
    md << "**" << failed.size() << " run(s) failed**; the frames they did not track count as failures:\n\n"
       << "| tracker | sequence | seed | error |\n|---|---|---|---|\n";
    for (const auto& f : failed)
      md << "| " << markdown_cell(f.tracker) << " | " << markdown_cell(f.sequence) << " | " << f.seed << " | "
         << markdown_cell(f.error) << " |\n";
    md << "\n";
  }
  const std::string extra_head = protocol == Protocol::kPysot ? " N.Prec AUC |" : protocol == Protocol::kGot10k ? " AO | SR0.5 | SR0.75 |" : "";
  const std::string extra_rule = protocol == Protocol::kPysot ? "---|" : protocol == Protocol::kGot10k ? "---|---|---|" : "";
  md << "| tracker | AUC | P@20 |" << extra_head << " AUC std | seq. std | fps | seeds | lost (re-acq.) | ROC AUC | located / lost |\n"
     << "|---|---|---|" << extra_rule << "---|---|---|---|---|---|---|\n";
  std::set<std::string> common;  // the scored sequences every tracker has
  for (const auto& a : annotations)
    if (a.scored) common.insert(a.name);
  for (const auto* t : order) {
    for (const auto& name : t->missing_sequences) common.erase(name);
    std::string name = markdown_cell(t->name);
    if (t->external)
      name += t->missing_sequences.empty() ? " (published)"
                                           : " (published; " + std::to_string(t->sequences.size()) + " of " +
                                                 std::to_string(annotations.size()) + " sequences)";
    const auto score = [&](double v) { return t->scored ? fixed(v, 3) : std::string("-"); };
    std::string extra;
    if (protocol == Protocol::kPysot) extra = " " + score(t->norm_precision_auc) + " |";
    if (protocol == Protocol::kGot10k)
      extra = t->got10k ? " " + fixed(t->got10k->ao, 3) + " | " + fixed(t->got10k->sr50, 3) + " | " + fixed(t->got10k->sr75, 3) + " |"
                        : " - | - | - |";
    md << "| " << name << " | " << score(t->auc) << " | " << score(t->precision20) << " |" << extra << " "
       << fixed(t->auc_std, 3) << " | " << fixed(t->sequence_seed_std, 3) << " | " << optional(t->fps, 1) << " | "
       << t->seeds << " | " << optional(t->lost_frames, 0)
       << (t->reacquisitions ? " (" + fixed(*t->reacquisitions, 0) + ")" : std::string()) << " | " << optional(t->confidence_roc_auc, 3) << " | "
       << (t->located_on_target ? fixed(*t->located_on_target, 2) + " / " + fixed(*t->lost_off_target, 2)
                                : std::string("-"))
       << " |\n";
  }
  if (common.size() < annotations.size() - unscored && !common.empty()) {
    // AUC and P@20 are means of the sequences' values, so a subset's are too.
    md << "\nOn the " << common.size() << " sequences every tracker has:\n\n| tracker | AUC | P@20 |\n|---|---|---|\n";
    for (const auto* t : order) {
      double auc = 0, p20 = 0;
      for (const auto& name : common) auc += t->sequences.at(name).auc, p20 += t->sequences.at(name).precision20;
      md << "| " << markdown_cell(t->name) << " | " << fixed(auc / common.size(), 3) << " | "
         << fixed(p20 / common.size(), 3) << " |\n";
    }
  }
  md << "\n## Per sequence (AUC / P@20)\n\n";
  header("sequence", "frames", order);
  for (const auto& a : annotations) {
    md << "| " << markdown_cell(a.name) << " | " << a.groundtruth.size() << " |";
    for (const auto* t : order) {
      const auto it = t->sequences.find(a.name);
      md << " " << (it == t->sequences.end() || !it->second.scored ? std::string("-") : fixed(it->second.auc, 3) + " / " +
                                                                     fixed(it->second.precision20, 3))
         << " |";
    }
    md << "\n";
  }
  std::vector<const TrackerSummary*> recorded;  // trackers whose runs were recorded (not published results)
  for (const auto* t : order)
    if (std::any_of(t->sequences.begin(), t->sequences.end(), [](const auto& s) { return !s.second.first_failure.empty(); }))
      recorded.push_back(t);
  if (!recorded.empty()) {
    md << "\n## Where the target was first lost\n\nPer seed: the first frame whose overlap is 0, and the score "
       << "there (- : never).\n\n";
    header("sequence", "frames", recorded);
    for (const auto& a : annotations) {
      md << "| " << markdown_cell(a.name) << " | " << a.groundtruth.size() << " |";
      for (const auto* t : recorded) {
        const auto it = t->sequences.find(a.name);
        std::string cell;
        if (it != t->sequences.end())
          for (const auto& f : it->second.first_failure)
            cell += (cell.empty() ? "" : ", ") +
                    (f.frame ? std::to_string(f.frame) + (f.score ? " (" + fixed(*f.score, 2) + ")" : "") : "-");
        md << " " << (cell.empty() ? "" : cell) << " |";
      }
      md << "\n";
    }
  }
  md << timing_table(trackers);
  const auto codes = attribute_codes(annotations);
  if (!codes.empty()) {
    md << "\n## Per attribute (AUC)\n\n";
    header("attribute", "sequences", order);
    for (const auto& code : codes) {
      const auto n = std::count_if(annotations.begin(), annotations.end(), [&](const Annotation& a) {
        return std::count(a.attributes.begin(), a.attributes.end(), code) > 0;
      });
      md << "| " << markdown_cell(attribute_name(code)) << " (" << markdown_cell(code) << ") | " << n << " |";
      for (const auto* t : order) {
        const auto it = t->attributes.find(code);
        md << " " << (it == t->attributes.end() ? std::string("-") : fixed(it->second.auc(), 3)) << " |";
      }
      md << "\n";
    }
  }
  return md.str();
}

}  // namespace ilnet
