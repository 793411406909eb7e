// Trackers x sequences x seeds, in parallel over sequences, then scoring.
#include "ilnet/evaluate.hpp"

#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/core.hpp>

#include "ilnet/error.hpp"
#include "ilnet/run.hpp"
#include "ilnet/threads.hpp"
#include "ilnet/tracker.hpp"

namespace ilnet {

namespace {

struct Job {
  std::string tracker;
  const Sequence* sequence;
  int seed_index;
  std::uint64_t seed;
  RunTiming timing;
};

}  // namespace

fs::path result_dir(const fs::path& out, const std::string& tracker, int seed_index) {
  return seed_index == 0 ? out / tracker : out / tracker / ("seed" + std::to_string(seed_index + 1));
}

EvalReport run_evaluation(const EvalOptions& o) {
  if (o.trackers.empty()) throw Error("--trackers: no tracker named");
  if (o.jobs < 1 || o.seeds < 1) throw Error("jobs and seeds must be at least 1");
  if (o.threads < 0) throw Error("threads must be 0 (all available CPUs) or more");
  std::map<std::string, int> seeds_of;
  for (const auto& name : o.trackers) seeds_of[name] = is_randomised(name) ? o.seeds : 1;
  for (const auto& [name, dir] : o.external) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) fail(dir, "no such results folder (--external " + name + ")");
  }

  const auto sequences = load_dataset(o.dataset, o.sequences);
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

  const int previous_threads = cv::getNumThreads();
  if (o.jobs > 1) cv::setNumThreads(1);  // parallel over sequences, not inside a tracker
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::string first_error;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < jobs.size();) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error.empty()) return;
      }
      Job& job = jobs[i];
      try {
        auto tracker = create_tracker(job.tracker, TrackerOptions{job.seed, o.backbone, o.backbone_model, threads_for(i)});
        auto frames = open_frames(*job.sequence);
        const fs::path dir = result_dir(o.out, job.tracker, job.seed_index);
        RunOptions run;
        run.boxes_out = dir / (job.sequence->name + ".txt");
        run.stats_out = dir / (job.sequence->name + ".stats.json");
        run.seed = job.seed;
        run.input = job.sequence->root.string();
        run.init_source = job.sequence->groundtruth_file.string() + ":1";
        const RunSummary s = run_tracker(*tracker, *frames, job.sequence->groundtruth.front(), run);
        job.timing = {s.frames.size(), s.tracking_s, s.first_frame_s, s.stage_times};
        std::lock_guard<std::mutex> lock(mutex);
        char line[256];
        std::snprintf(line, sizeof line, "[%zu/%zu] %s %s%s: %zu frames, %.1f fps", ++done, jobs.size(),
                      job.tracker.c_str(), job.sequence->name.c_str(),
                      seeds_of.at(job.tracker) > 1 ? (" seed " + std::to_string(job.seed)).c_str() : "",
                      s.frames.size(), s.fps);
        if (o.log) o.log(line);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (first_error.empty()) first_error = e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < workers; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  cv::setNumThreads(previous_threads);
  if (!first_error.empty()) throw Error(first_error);

  EvalReport report;
  for (const auto& seq : sequences)
    report.annotations.push_back({seq.name, seq.groundtruth, seq.groundtruth_file, seq.attributes});
  // Scores come from the files on disk, so what is reported is what was written.
  for (const auto& name : o.trackers) {
    TrackerResults results{name, false, {}};
    std::vector<std::string> warnings;
    for (int s = 0; s < seeds_of.at(name); ++s) {
      SeedResults seed = score_result_files(result_dir(o.out, name, s), report.annotations, true, warnings);
      for (const auto& job : jobs)
        if (job.tracker == name && job.seed_index == s) seed.timing[job.sequence->name] = job.timing;
      results.seeds.push_back(std::move(seed));
    }
    report.trackers.push_back(summarize(results, report.annotations));
  }
  for (const auto& [name, dir] : o.external) {
    std::vector<std::string> warnings;
    TrackerResults results{name, true, {score_result_files(dir, report.annotations, o.strict, warnings)}};
    for (const auto& w : warnings)
      if (o.log) o.log("warning: " + w);
    report.trackers.push_back(summarize(results, report.annotations));
  }
  write_text_file(o.out / "summary.json", summary_json(report.trackers, report.annotations));
  write_text_file(o.out / "summary.md", summary_markdown(report.trackers, report.annotations));
  write_plots(o.out / "plots", report.trackers, report.annotations);
  return report;
}

}  // namespace ilnet
