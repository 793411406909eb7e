#pragma once
// Running trackers over a dataset and scoring them: what `ilnet eval` does.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ilnet/report.hpp"

namespace ilnet {

struct EvalOptions {
  std::filesystem::path dataset;       // dataset folder (data.hpp: load_dataset)
  DatasetFormat format = DatasetFormat::kAuto;  // its layout (kAuto: detected)
  std::vector<std::string> trackers;   // factory names
  std::vector<std::string> sequences;  // empty: all
  std::filesystem::path out;           // output folder
  int jobs = 1;                        // sequences tracked at once
  int threads = 0;                     // OpenMP threads in all, divided among the jobs (0: available_cpus())
  bool adaptive_threads = false;       // each job's share is its most (TrackerOptions::adaptive_threads)
  int seeds = 1;                       // runs of each randomised tracker
  std::uint64_t first_seed = 0;        // seeds first_seed .. first_seed + seeds - 1
  std::string backbone, backbone_model;  // CNN trackers' backbone (empty: their default)
  std::string models_dir;              // CNN trackers: TrackerOptions::models_dir
  std::map<std::string, std::string> params;  // tracker parameters (TrackerOptions::params)
  std::vector<std::pair<std::string, std::filesystem::path>> external;  // published results to compare
  bool strict = false;                 // external results shorter than the ground truth are errors
  std::function<void(const std::string&)> log;  // one line per finished run and per warning (may be empty)
  // Checked between frames and runs: a non-zero value (a signal number) stops
  // the evaluation; runs not started are skipped and no summary is written.
  const std::atomic<int>* stop = nullptr;
  // Skip the runs whose files in `out` are complete and valid (written to the
  // end, no error): a killed evaluation restarted with the same options does
  // only what is left, and its summary is that of an uninterrupted one.
  bool resume = false;
  // Run only shard `shard` (1..shards) of the runs, dealt out by frame count
  // (deterministic): the shard writes its runs and shard-K-of-N.json to
  // `out`, and no summary; merge_evaluation() makes it from all N.
  int shard = 1, shards = 1;
  // Result formats to write under <out>/export/ with the summary
  // ("got10k", "trackingnet"; result_export); the dataset's own server
  // format (GOT-10k, TrackingNet) is always written.
  std::vector<std::string> exports;
  // Folders of shards to merge (merge_evaluation; run_evaluation merges
  // when it is not empty).
  std::vector<std::filesystem::path> merge;
};

struct EvalReport {
  std::vector<TrackerSummary> trackers;  // in the order run, then the external ones
  std::vector<Annotation> annotations;
  std::vector<FailedRun> failed;         // runs that stopped on an error (scored with failures)
  int interrupted_by = 0;                // the signal that stopped the evaluation, 0 if none
};

// Result folder of one tracker and seed: <out>/<tracker> for the first seed,
// <out>/<tracker>/seed<k> for the k-th (k >= 2).
std::filesystem::path result_dir(const std::filesystem::path& out, const std::string& tracker, int seed_index);

// Requires: at least one tracker, jobs >= 1, seeds >= 1, threads >= 0.
// Checks before any work: tracker names (known, none twice), external results
// (parsed and counted against the ground truth, no name shared with a
// tracker), and that `out` is no input. Then reads each CNN tracker's model
// once (TrackerInfo::backbone, or `backbone`), shared by all its runs; when it
// cannot be read, each run of that tracker fails with that error. OpenCV's own
// thread pool is the caller's to set (the CLI sets 1 thread with jobs > 1). The OpenMP threads are divided among
// the jobs: run k (from 0) of n gets max(1, threads / J) with J = jobs for the
// first `jobs` runs and min(jobs, n - k) after them, so that the last runs
// take the share of the jobs that are done. Writes <Seq>.txt and
// <Seq>.stats.json per run (as .part files while it runs, renamed when it
// ends, the stats last: a killed run leaves no file a reader could take for
// a finished one), then shard-K-of-N.json (the runs and the options that
// define them) and, for a whole evaluation (shards = 1), summary.json,
// summary.md and plots/ under `out`. A run that fails (an unreadable frame, a tracker error) is recorded
// in `failed` and in the summary, its missing frames count as failures, and
// the other runs go on. Throws ilnet::Error on bad input; results written
// before it are kept.
EvalReport run_evaluation(const EvalOptions& options);

// The summary of an evaluation run in shards (options.merge: their `out`
// folders, several shards each if they shared one): from the shards'
// manifests and result files, into options.out, as run_evaluation() would
// have written it. The dataset is the manifests' unless options.dataset is
// given; options.external adds published results. Throws ilnet::Error naming
// the file or shard when a shard is missing or repeated, the manifests
// belong to different evaluations, a run is missing, repeated or foreign,
// or a run's files are missing or malformed.
EvalReport merge_evaluation(const EvalOptions& options);

}  // namespace ilnet
