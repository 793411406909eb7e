// The report of an evaluation from its runs' files, and the merge of shards.
#include "eval_runs.hpp"

#include <algorithm>
#include <tuple>

#include "ilnet/error.hpp"
#include "ilnet/tracker.hpp"
#include "result_export.hpp"
#include "run_files.hpp"

namespace ilnet {

namespace fs = std::filesystem;

namespace eval {

namespace {

// What a failed run left: its boxes so far, scored with the rest as failures.
SequenceScore score_partial_run(const fs::path& file, const Annotation& a) {
  std::vector<Box> boxes;
  try {
    boxes = read_box_file(file);
  } catch (const Error&) {
    boxes.clear();  // missing or empty: every frame counts as a failure
  }
  if (boxes.size() > a.groundtruth.size()) boxes.resize(a.groundtruth.size());
  return score_sequence(a.groundtruth, boxes, scoring_rules(a));
}

}  // namespace

std::map<std::string, int> seeds_of_trackers(const std::vector<std::string>& trackers, int seeds) {
  std::map<std::string, int> out;
  for (const auto& name : trackers) out[name] = is_randomised(name) ? seeds : 1;
  return out;
}

std::vector<RunKey> all_runs(const std::vector<std::string>& trackers, const std::map<std::string, int>& seeds_of,
                             std::uint64_t first_seed, const std::vector<Annotation>& annotations) {
  std::vector<RunKey> runs;
  for (const auto& name : trackers)
    for (int s = 0; s < seeds_of.at(name); ++s)
      for (const auto& a : annotations) runs.push_back({name, s, first_seed + std::uint64_t(s), a.name, a.groundtruth.size()});
  return runs;
}

std::vector<TrackerSummary> external_summaries(const EvalOptions& o, const std::vector<Annotation>& annotations) {
  std::vector<TrackerSummary> out;
  for (const auto& [name, dir] : o.external) {
    std::vector<std::string> warnings;
    TrackerResults results{name, true, {score_result_files(dir, annotations, o.strict, warnings)}};
    for (const auto& w : warnings)
      if (o.log) o.log("warning: " + w);
    out.push_back(summarize(results, annotations));
  }
  return out;
}

EvalReport report_from_files(const std::vector<RunKey>& runs, const std::vector<fs::path>& dirs,
                             const std::vector<std::string>& trackers, const std::map<std::string, int>& seeds_of,
                             std::vector<Annotation> annotations, const std::vector<TrackerSummary>& external) {
  EvalReport report;
  report.annotations = std::move(annotations);
  std::map<std::string, const Annotation*> annotation_of;
  for (const auto& a : report.annotations) annotation_of[a.name] = &a;
  std::map<std::string, TrackerResults> results;
  for (const auto& name : trackers)
    results[name] = {name, false, std::vector<SeedResults>(std::size_t(seeds_of.at(name)))};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunKey& run = runs[i];
    const Annotation& a = *annotation_of.at(run.sequence);
    const RunFiles files = run_files(dirs[i], run.sequence);
    SeedResults& seed = results.at(run.tracker).seeds.at(std::size_t(run.seed_index));
    const StoredRun stored = read_run(files.stats);
    if (!stored.error.empty()) {
      report.failed.push_back({run.tracker, run.sequence, run.seed, stored.error});
      if (a.scored) seed.scores[a.name] = score_partial_run(files.boxes, a);
      continue;
    }
    if (a.scored) {
      std::vector<std::string> warnings;
      seed.scores[a.name] = score_result_files(files.boxes, {a}, true, warnings).scores.at(a.name);
    }
    seed.runs[a.name] = stored.record;
  }
  sort_failed(report.failed);
  for (const auto& name : trackers) report.trackers.push_back(summarize(results.at(name), report.annotations));
  report.trackers.insert(report.trackers.end(), external.begin(), external.end());
  return report;
}

void sort_failed(std::vector<FailedRun>& failed) {
  std::sort(failed.begin(), failed.end(), [](const FailedRun& a, const FailedRun& b) {
    return std::tie(a.tracker, a.seed, a.sequence) < std::tie(b.tracker, b.seed, b.sequence);
  });
}

std::vector<NamedPath> summary_outputs(const fs::path& out) {
  return {{"--out", out / "plots", true}, {"--out", out / "summary.json"}, {"--out", out / "summary.md"}};
}

void write_report(const fs::path& out, const EvalReport& report) {
  write_text_file(out / "summary.json", summary_json(report.trackers, report.annotations, report.failed));
  write_text_file(out / "summary.md", summary_markdown(report.trackers, report.annotations, report.failed));
  write_plots(out / "plots", report.trackers, report.annotations);
}

std::vector<NamedPath> export_outputs(const EvalOptions& o, DatasetFormat format) {
  if (exports_for(o.exports, format).empty()) return {};
  return {{"--out", o.out / "export", true}};
}

void write_exports(const EvalOptions& o, DatasetFormat format, const std::vector<RunKey>& runs,
                   const std::vector<fs::path>& dirs) {
  for (const ExportFormat f : exports_for(o.exports, format)) {
    std::vector<std::string> warnings;
    export_results(o.out, f, runs, dirs, warnings);
    if (!o.log) continue;
    for (const auto& w : warnings) o.log("warning: " + w);
    o.log("wrote " + export_name(f) + " results to " + export_dir(o.out, f).string());
  }
}

std::vector<Annotation> annotations_of(const std::vector<Sequence>& sequences) {
  std::vector<Annotation> out;
  for (const auto& seq : sequences) out.push_back(annotation_of(seq));
  return out;
}

}  // namespace eval

EvalReport merge_evaluation(const EvalOptions& o) {
  if (o.merge.empty()) throw Error("--merge: no shard folders named");
  std::vector<eval::Manifest> manifests;
  std::vector<NamedPath> inputs;
  for (const auto& dir : o.merge) {
    for (auto& m : eval::read_manifests(dir)) manifests.push_back(std::move(m));
    inputs.push_back({"--merge", dir, true});
  }
  const nlohmann::json& config = manifests.front().config;
  std::vector<std::string> trackers, sequences;
  std::string config_dataset, config_format = "auto";
  int seeds = 1;
  std::uint64_t first_seed = 0;
  try {
    trackers = config.at("trackers").get<std::vector<std::string>>();
    sequences = config.at("sequences").get<std::vector<std::string>>();
    config_dataset = config.at("dataset").get<std::string>();
    seeds = config.at("seeds").get<int>();
    first_seed = config.at("first_seed").get<std::uint64_t>();
    if (config.contains("format")) config_format = config.at("format").get<std::string>();
  } catch (const std::exception&) {
    fail(manifests.front().file, "has no trackers, sequences, dataset, seeds or first_seed in its config");
  }
  if (seeds < 1 || seeds > 1000) fail(manifests.front().file, "names " + std::to_string(seeds) + " seeds (1 to 1000)");
  for (const auto& name : trackers) tracker_info(name);  // a tracker this build does not know: an error here
  const fs::path dataset = o.dataset.empty() ? fs::path(config_dataset) : o.dataset;
  DatasetFormat format = o.format;
  if (format == DatasetFormat::kAuto) {
    try {
      format = parse_dataset_format(config_format);
    } catch (const Error&) {
      fail(manifests.front().file, "names an unknown dataset format '" + config_format + "'");
    }
  }
  if (format == DatasetFormat::kAuto) format = detect_dataset_format(dataset);
  inputs.push_back({"--dataset", dataset});
  check_plot_folder(o.out / "plots");
  auto outputs = eval::summary_outputs(o.out);
  for (auto& p : eval::export_outputs(o, format)) outputs.push_back(std::move(p));
  check_output_paths(outputs, inputs);

  std::vector<Annotation> annotations = eval::annotations_of(load_dataset(dataset, sequences, format));
  const auto seeds_of = eval::seeds_of_trackers(trackers, seeds);
  const auto runs = eval::all_runs(trackers, seeds_of, first_seed, annotations);
  const auto owners = eval::match_runs(manifests, runs);
  std::vector<fs::path> dirs;
  for (std::size_t i = 0; i < runs.size(); ++i) dirs.push_back(result_dir(owners[i]->dir, runs[i].tracker, runs[i].seed_index));
  const auto external = eval::external_summaries(o, annotations);
  EvalReport report = eval::report_from_files(runs, dirs, trackers, seeds_of, std::move(annotations), external);
  eval::write_report(o.out, report);
  eval::write_exports(o, format, runs, dirs);
  if (o.log)
    o.log("merged " + std::to_string(manifests.size()) + " shards, " + std::to_string(runs.size()) + " runs into " +
          o.out.string());
  return report;
}

}  // namespace ilnet
