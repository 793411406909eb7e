// Trackers x sequences x seeds, in parallel over sequences, then scoring.
#include "ilnet/evaluate.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

#include <opencv2/core.hpp>

#include "ilnet/error.hpp"
#include "ilnet/run.hpp"
#include "ilnet/threads.hpp"
#include "ilnet/tracker.hpp"

namespace fs = std::filesystem;

namespace ilnet {

namespace {

struct Job {
  std::string tracker;
  const Sequence* sequence;
  int seed_index;
  std::uint64_t seed;
  RunRecord record;
};

}  // namespace

fs::path result_dir(const fs::path& out, const std::string& tracker, int seed_index) {
  return seed_index == 0 ? out / tracker : out / tracker / ("seed" + std::to_string(seed_index + 1));
}

namespace {

constexpr int kMaxSeeds = 1000;

void check_names(const EvalOptions& o) {
  if (o.trackers.empty()) throw Error("--trackers: no tracker named");
  if (o.jobs < 1 || o.seeds < 1) throw Error("jobs and seeds must be at least 1");
  if (o.seeds > kMaxSeeds) throw Error("--seeds: at most " + std::to_string(kMaxSeeds) + " runs of a tracker");
  std::set<std::string> names;
  for (const auto& name : o.trackers)
    if (!names.insert(name).second) throw Error("--trackers: '" + name + "' is named twice");
  if (o.threads < 0) throw Error("threads must be 0 (all available CPUs) or more");
  TrackerOptions with_params;
  with_params.params = o.params;
  for (const auto& name : o.trackers) check_tracker_params(name, with_params);
  for (const auto& [name, dir] : o.external) {
    if (!names.insert(name).second)
      throw Error("--external " + name + ": the name is already taken by a tracker or another --external");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) fail(dir, "no such results folder (--external " + name + ")");
  }
}

// Seed folders of an earlier evaluation with more seeds would sit beside the
// new summary as if they belonged to it.
void remove_stale_seed_folders(const fs::path& tracker_dir, int seeds, const std::function<void(const std::string&)>& log) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(tracker_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 5 || name.compare(0, 4, "seed") != 0 || !entry.is_directory(ec)) continue;
    if (name.find_first_not_of("0123456789", 4) != std::string::npos) continue;
    if (std::stoll(name.substr(4).substr(0, 9)) <= seeds) continue;
    fs::remove_all(entry.path(), ec);
    if (ec) fail(entry.path(), "stale results of an earlier run cannot be removed: " + ec.message());
    if (log) log("removed " + entry.path().string() + " (an earlier evaluation's seed)");
  }
}

// What a failed run left: its boxes so far, scored with the rest as failures.
SequenceScore score_partial_run(const fs::path& file, const Annotation& a) {
  std::vector<Box> boxes;
  try {
    boxes = read_box_file(file);
  } catch (const Error&) {
    boxes.clear();  // missing or empty: every frame counts as a failure
  }
  if (boxes.size() > a.groundtruth.size()) boxes.resize(a.groundtruth.size());
  return score_sequence(a.groundtruth, boxes);
}

// A CNN tracker's network, read once and shared by all its runs, or why it
// could not be read (each of the tracker's runs then fails with that, as a
// run that cannot build its tracker does; the other trackers still run).
struct LoadedModel {
  std::shared_ptr<const Model> model;
  std::string error;
};

// Tracker name -> its model, for the CNN trackers (TrackerInfo::backbone).
std::map<std::string, LoadedModel> load_models(const EvalOptions& o) {
  std::map<std::string, LoadedModel> by_backbone, out;
  for (const auto& name : o.trackers) {
    if (tracker_info(name).backbone.empty()) continue;  // not a CNN tracker
    const std::string backbone = o.backbone.empty() ? tracker_info(name).backbone : o.backbone;
    if (!by_backbone.count(backbone)) {
      LoadedModel& loaded = by_backbone[backbone];
      try {
        loaded.model = load_model(backbone, o.backbone_model, o.models_dir);
      } catch (const Error& e) {
        loaded.error = e.what();
      }
    }
    out[name] = by_backbone.at(backbone);
  }
  return out;
}

RunRecord record_of(const RunSummary& s) {
  RunRecord r{s.frames.size(), s.tracking_s, s.first_frame_s, s.stage_times, {}, {}};
  for (const auto& f : s.frames) {
    r.scores.push_back(f.score ? *f.score : std::nan(""));
    r.located.push_back(f.located);
  }
  return r;
}

}  // namespace

EvalReport run_evaluation(const EvalOptions& o) {
  check_names(o);
  std::map<std::string, int> seeds_of;
  for (const auto& name : o.trackers) seeds_of[name] = is_randomised(name) ? o.seeds : 1;
  std::vector<NamedPath> inputs = {{"--dataset", o.dataset}, {"--backbone-model", o.backbone_model}};
  for (const auto& [name, dir] : o.external) inputs.push_back({"--external " + name, dir});
  // What eval writes: a folder per tracker, the plots, the two summaries.
  std::vector<NamedPath> outputs = {{"--out", o.out / "plots", true},
                                    {"--out", o.out / "summary.json"},
                                    {"--out", o.out / "summary.md"}};
  for (const auto& name : o.trackers) outputs.push_back({"--out", o.out / name, true});
  check_plot_folder(o.out / "plots");
  check_output_paths(outputs, inputs);

  const auto sequences = load_dataset(o.dataset, o.sequences);
  EvalReport report;
  for (const auto& seq : sequences)
    report.annotations.push_back({seq.name, seq.groundtruth, seq.groundtruth_file, seq.attributes});
  // Published results are read and checked before minutes of tracking.
  std::vector<TrackerSummary> external;
  for (const auto& [name, dir] : o.external) {
    std::vector<std::string> warnings;
    TrackerResults results{name, true, {score_result_files(dir, report.annotations, o.strict, warnings)}};
    for (const auto& w : warnings)
      if (o.log) o.log("warning: " + w);
    external.push_back(summarize(results, report.annotations));
  }
  const auto models = load_models(o);
  for (const auto& name : o.trackers) remove_stale_seed_folders(o.out / name, seeds_of.at(name), o.log);

  std::vector<Job> jobs;
  for (const auto& name : o.trackers)
    for (int s = 0; s < seeds_of.at(name); ++s)
      for (const auto& seq : sequences) jobs.push_back({name, &seq, s, o.first_seed + s, {}});
  const int workers = std::min<int>(o.jobs, int(jobs.size()));
  const int total_threads = o.threads > 0 ? o.threads : available_cpus();
  // The threads are shared by the jobs running at once. A run started after
  // the first `workers`, with fewer runs left than workers, also takes the
  // share of the workers that are about to idle (it shares the CPUs with the
  // runs still going until they end).
  auto threads_for = [&](std::size_t i) {
    const int sharing = int(i) < workers ? workers : std::min(workers, int(jobs.size() - i));
    return std::max(1, total_threads / std::max(1, sharing));
  };

  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::set<std::size_t> failed_jobs;
  auto stopped = [&] { return o.stop && o.stop->load(); };
  auto worker = [&] {
    for (std::size_t i; !stopped() && (i = next++) < jobs.size();) {
      Job& job = jobs[i];
      const std::string seed_note = seeds_of.at(job.tracker) > 1 ? " seed " + std::to_string(job.seed) : "";
      try {
        TrackerOptions options{job.seed, o.backbone, o.backbone_model, threads_for(i), o.adaptive_threads};
        options.params = o.params;
        options.models_dir = o.models_dir;
        if (const auto m = models.find(job.tracker); m != models.end()) {
          if (!m->second.error.empty()) throw Error(m->second.error);
          options.model = m->second.model;
        }
        auto tracker = create_tracker(job.tracker, options);
        auto frames = open_frames(*job.sequence);
        const fs::path dir = result_dir(o.out, job.tracker, job.seed_index);
        RunOptions run;
        run.boxes_out = dir / (job.sequence->name + ".txt");
        run.stats_out = dir / (job.sequence->name + ".stats.json");
        run.seed = job.seed;
        run.input = job.sequence->root.string();
        run.init_source = job.sequence->groundtruth_file.string() + ":1";
        run.score_note = tracker_info(job.tracker).score_note;
        run.stop = o.stop;
        run.warn = [&](const std::string& line) {
          std::lock_guard<std::mutex> lock(mutex);
          if (o.log) o.log("warning: " + line);
        };
        const RunSummary s = run_tracker(*tracker, *frames, job.sequence->groundtruth.front(), run);
        job.record = record_of(s);
        std::lock_guard<std::mutex> lock(mutex);
        if (s.interrupted_by) return;
        const std::string fps = s.fps ? cv::format("%.1f fps", *s.fps) : std::string("fps n/a");
        if (o.log)
          o.log("[" + std::to_string(++done) + "/" + std::to_string(jobs.size()) + "] " + job.tracker + " " +
                job.sequence->name + seed_note + ": " + std::to_string(s.frames.size()) + " frames, " + fps);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        failed_jobs.insert(i);
        report.failed.push_back({job.tracker, job.sequence->name, job.seed, e.what()});
        if (o.log)
          o.log("[" + std::to_string(++done) + "/" + std::to_string(jobs.size()) + "] " + job.tracker + " " +
                job.sequence->name + seed_note + ": FAILED: " + e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < workers; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (stopped()) {
    report.interrupted_by = o.stop->load();
    return report;
  }
  std::sort(report.failed.begin(), report.failed.end(), [](const FailedRun& a, const FailedRun& b) {
    return std::tie(a.tracker, a.seed, a.sequence) < std::tie(b.tracker, b.seed, b.sequence);
  });

  // Scores come from the files on disk, so what is reported is what was written.
  for (const auto& name : o.trackers) {
    TrackerResults results{name, false, {}};
    for (int s = 0; s < seeds_of.at(name); ++s) {
      std::vector<Annotation> finished;
      SeedResults seed;
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        const Job& job = jobs[i];
        if (job.tracker != name || job.seed_index != s) continue;
        const Annotation& a = report.annotations[std::size_t(job.sequence - sequences.data())];
        if (failed_jobs.count(i)) seed.scores[a.name] = score_partial_run(result_dir(o.out, name, s) / (a.name + ".txt"), a);
        else finished.push_back(a);
        if (!failed_jobs.count(i)) seed.runs[job.sequence->name] = job.record;
      }
      if (!finished.empty()) {
        std::vector<std::string> warnings;
        SeedResults scored = score_result_files(result_dir(o.out, name, s), finished, true, warnings);
        seed.scores.insert(scored.scores.begin(), scored.scores.end());
      }
      results.seeds.push_back(std::move(seed));
    }
    report.trackers.push_back(summarize(results, report.annotations));
  }
  report.trackers.insert(report.trackers.end(), external.begin(), external.end());
  write_text_file(o.out / "summary.json", summary_json(report.trackers, report.annotations, report.failed));
  write_text_file(o.out / "summary.md", summary_markdown(report.trackers, report.annotations, report.failed));
  write_plots(o.out / "plots", report.trackers, report.annotations);
  return report;
}

}  // namespace ilnet
