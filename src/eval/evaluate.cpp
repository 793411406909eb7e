// Trackers x sequences x seeds (or one shard of them), in parallel over
// sequences, then scoring.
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
#include "eval_runs.hpp"
#include "result_export.hpp"
#include "run_files.hpp"

namespace fs = std::filesystem;

namespace ilnet {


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
  eval::exports_for(o.exports, DatasetFormat::kAuto);  // each name known, none twice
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
    if (ec && ec != std::errc::no_such_file_or_directory)  // another shard may have removed it first
      fail(entry.path(), "stale results of an earlier run cannot be removed: " + ec.message());
    if (log) log("removed " + entry.path().string() + " (an earlier evaluation's seed)");
  }
}

std::vector<std::string> names_of(const std::vector<Annotation>& annotations) {
  std::vector<std::string> out;
  for (const auto& a : annotations) out.push_back(a.name);
  return out;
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

// A run of this process: what it runs and on which sequence.
struct Job {
  eval::RunKey key;
  const Sequence* sequence;
};

}  // namespace

EvalReport run_evaluation(const EvalOptions& o) {
  if (!o.merge.empty()) return merge_evaluation(o);
  check_names(o);
  eval::check_shard(o.shard, o.shards);
  const auto seeds_of = eval::seeds_of_trackers(o.trackers, o.seeds);
  std::vector<NamedPath> inputs = {{"--dataset", o.dataset}, {"--backbone-model", o.backbone_model}};
  for (const auto& [name, dir] : o.external) inputs.push_back({"--external " + name, dir});
  const DatasetFormat format = o.format == DatasetFormat::kAuto ? detect_dataset_format(o.dataset) : o.format;
  // What eval writes: a folder per tracker, the manifest, the plots, the two
  // summaries and the server exports (a shard of several writes neither).
  std::vector<NamedPath> outputs = o.shards == 1 ? eval::summary_outputs(o.out) : std::vector<NamedPath>();
  if (o.shards == 1)
    for (auto& p : eval::export_outputs(o, format)) outputs.push_back(std::move(p));
  outputs.push_back({"--out", eval::manifest_path(o.out, o.shard, o.shards)});
  for (const auto& name : o.trackers) outputs.push_back({"--out", o.out / name, true});
  if (o.shards == 1) check_plot_folder(o.out / "plots");
  check_output_paths(outputs, inputs);

  const auto sequences = load_dataset(o.dataset, o.sequences, format);
  std::vector<Annotation> annotations = eval::annotations_of(sequences);
  const auto external = o.shards == 1 ? eval::external_summaries(o, annotations) : std::vector<TrackerSummary>();
  const auto models = load_models(o);
  for (const auto& name : o.trackers) remove_stale_seed_folders(o.out / name, seeds_of.at(name), o.log);

  const auto runs = eval::all_runs(o.trackers, seeds_of, o.first_seed, annotations);
  const nlohmann::json config = eval::eval_config(o, format, names_of(annotations));
  const fs::path manifest = eval::manifest_path(o.out, o.shard, o.shards);
  std::error_code ec;
  if (o.resume && fs::exists(manifest, ec) && eval::read_manifest(manifest).config != config)
    fail(manifest, "was written by an evaluation with other options: --resume would mix their runs (use another "
                   "--out, or leave --resume out)");
  std::vector<eval::RunKey> mine;  // this shard's runs
  std::vector<Job> jobs;
  for (std::size_t i : eval::shard_runs(runs, o.shard, o.shards)) {
    mine.push_back(runs[i]);
    const auto seq = std::find_if(sequences.begin(), sequences.end(), [&](const Sequence& s) { return s.name == runs[i].sequence; });
    const eval::RunFiles files = eval::run_files(result_dir(o.out, runs[i].tracker, runs[i].seed_index), runs[i].sequence);
    if (o.resume && eval::run_complete(files, runs[i].frames, runs[i].seed, seq->root.string())) {
      if (o.log) o.log("kept " + runs[i].describe() + " (complete; --resume)");
      continue;
    }
    jobs.push_back({runs[i], &*seq});
  }
  eval::write_manifest(o.out, o.shard, o.shards, config, mine, false);  // replaces an earlier evaluation's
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
  std::vector<FailedRun> failed;  // this process's, for its report
  auto stopped = [&] { return o.stop && o.stop->load(); };
  auto progress = [&](const Job& job, const std::string& what) {
    if (!o.log) return;
    const std::string seed_note = seeds_of.at(job.key.tracker) > 1 ? " seed " + std::to_string(job.key.seed) : "";
    o.log("[" + std::to_string(++done) + "/" + std::to_string(jobs.size()) + "] " + job.key.tracker + " " +
          job.sequence->name + seed_note + ": " + what);
  };
  auto worker = [&] {
    for (std::size_t i; !stopped() && (i = next++) < jobs.size();) {
      const Job& job = jobs[i];
      const eval::RunFiles files = eval::run_files(result_dir(o.out, job.key.tracker, job.key.seed_index), job.sequence->name);
      RunOptions run;
      run.boxes_out = files.boxes_part();
      run.stats_out = files.stats_part();
      run.seed = job.key.seed;
      run.input = job.sequence->root.string();
      run.init_source = job.sequence->groundtruth_file.string() + ":1";
      run.score_note = tracker_info(job.key.tracker).score_note;
      run.stop = o.stop;
      run.warn = [&](const std::string& line) {
        std::lock_guard<std::mutex> lock(mutex);
        if (o.log) o.log("warning: " + line);
      };
      try {
        eval::forget_run(files);
        TrackerOptions options{job.key.seed, o.backbone, o.backbone_model, threads_for(i), o.adaptive_threads};
        options.params = o.params;
        options.models_dir = o.models_dir;
        if (const auto m = models.find(job.key.tracker); m != models.end()) {
          if (!m->second.error.empty()) throw Error(m->second.error);
          options.model = m->second.model;
        }
        auto tracker = create_tracker(job.key.tracker, options);
        auto frames = open_frames(*job.sequence);
        const RunSummary s = run_tracker(*tracker, *frames, job.sequence->groundtruth.front(), run);
        if (s.interrupted_by) return;  // its .part files stay: not a finished run
        eval::commit_run(files);
        std::lock_guard<std::mutex> lock(mutex);
        const std::string fps = s.fps ? cv::format("%.1f fps", *s.fps) : std::string("fps n/a");
        progress(job, std::to_string(s.frames.size()) + " frames, " + fps);
      } catch (const std::exception& e) {
        // The stats record the error (run_tracker wrote them, or they are
        // written here for a run that never started), so that the report,
        // a merge and --resume all see a failed run.
        try {
          std::error_code ec;
          if (!fs::exists(run.stats_out, ec)) eval::write_failed_run(files, job.key.tracker, run.input, job.key.seed, e.what());
          eval::commit_run(files);
        } catch (const Error&) {
          // the run's own error is the one to report
        }
        std::lock_guard<std::mutex> lock(mutex);
        failed.push_back({job.key.tracker, job.sequence->name, job.key.seed, e.what()});
        progress(job, std::string("FAILED: ") + e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < workers; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (stopped()) {
    EvalReport report;
    report.annotations = std::move(annotations);
    report.failed = std::move(failed);
    report.interrupted_by = o.stop->load();
    return report;
  }
  eval::write_manifest(o.out, o.shard, o.shards, config, mine, true);
  if (o.shards > 1) {  // the summary is the merge's
    EvalReport report;
    report.annotations = std::move(annotations);
    eval::sort_failed(failed);
    report.failed = std::move(failed);
    return report;
  }
  std::vector<fs::path> dirs;
  for (const auto& r : runs) dirs.push_back(result_dir(o.out, r.tracker, r.seed_index));
  EvalReport report = eval::report_from_files(runs, dirs, o.trackers, seeds_of, std::move(annotations), external);
  eval::write_report(o.out, report);
  eval::write_exports(o, format, runs, dirs);
  return report;
}

}  // namespace ilnet
