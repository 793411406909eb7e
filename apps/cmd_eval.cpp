// `ilnet eval`: several trackers over a dataset, in parallel over sequences,
// then scores, summary.json / summary.md and plots.
#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>

#include <opencv2/core.hpp>

#include "commands.hpp"
#include "ilnet/ilnet.hpp"
#include "ilnet/report.hpp"
#include "output.hpp"

namespace ilnet::app {

namespace {

struct EvalArgs {
  std::string dataset, trackers = default_tracker_name(), sequences, out = "eval_out";
  std::vector<std::string> external;
  int jobs = 1, seeds = 1;
  std::uint64_t seed = 0;
  bool strict = false;
};

struct Job {
  std::string tracker;
  const Sequence* sequence;
  int seed_index;
  std::uint64_t seed;
  fs::path boxes, stats;
  RunTiming timing;
};

// <out>/<tracker>/<seq>.txt for the first seed, <out>/<tracker>/seed<k>/<seq>.txt for seed k >= 2.
fs::path result_dir(const fs::path& out, const std::string& tracker, int seed_index) {
  return seed_index == 0 ? out / tracker : out / tracker / ("seed" + std::to_string(seed_index + 1));
}

}  // namespace

Command add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  app.add_option("--dataset,-d", a->dataset, "Folder of OTB sequences (img/ + groundtruth_rect.txt)")->required();
  app.add_option("--trackers", a->trackers, "Trackers to run, comma-separated")->capture_default_str();
  app.add_option("--sequences", a->sequences, "Only these sequences (comma-separated)");
  app.add_option("--out,-o", a->out, "Output folder")->capture_default_str();
  app.add_option("--jobs,-j", a->jobs, "Sequences tracked in parallel")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seeds", a->seeds, "Repeats of randomised trackers, seeds seed..seed+N-1")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", a->seed, "First seed")->capture_default_str();
  app.add_option("--external", a->external, "NAME=DIR of published <Seq>.txt results to compare; repeatable");
  app.add_flag("--strict", a->strict, "An external result shorter than its ground truth is an error");
  return [a] {
    const auto tracker_list = split_list(a->trackers);
    if (tracker_list.empty()) throw Error("--trackers: no tracker named");
    std::map<std::string, bool> randomised;
    for (const auto& name : tracker_list) randomised[name] = create_tracker(name)->randomised();  // checks names
    std::vector<std::pair<std::string, fs::path>> externals;
    for (const auto& spec : a->external) {
      const auto eq = spec.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
        throw Error("--external: expected NAME=DIR, got '" + spec + "'");
      externals.push_back({spec.substr(0, eq), spec.substr(eq + 1)});
    }

    const auto sequences = load_dataset(a->dataset, split_list(a->sequences));
    const fs::path out = a->out;
    std::vector<Job> jobs;
    for (const auto& name : tracker_list) {
      const int seeds = randomised[name] ? a->seeds : 1;
      for (int s = 0; s < seeds; ++s)
        for (const auto& seq : sequences) {
          const fs::path dir = result_dir(out, name, s);
          jobs.push_back({name, &seq, s, a->seed + s, dir / (seq.name + ".txt"), dir / (seq.name + ".stats.json"), {}});
        }
    }

    if (a->jobs > 1) cv::setNumThreads(1);  // parallel over sequences, not inside a tracker
    std::atomic<std::size_t> next{0}, done{0};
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
          auto tracker = create_tracker(job.tracker, TrackerOptions{job.seed});
          auto frames = open_frames(*job.sequence);
          RunOptions options;
          options.boxes_out = job.boxes;
          options.stats_out = job.stats;
          options.seed = job.seed;
          options.input = job.sequence->root.string();
          options.init_source = job.sequence->groundtruth_file.string() + ":1";
          const RunSummary s = run_tracker(*tracker, *frames, job.sequence->groundtruth.front(), options);
          job.timing = {s.frames.size(), s.tracking_s, s.first_frame_s};
          std::lock_guard<std::mutex> lock(mutex);
          std::fprintf(stderr, "[%zu/%zu] %s %s%s: %zu frames, %.1f fps\n", ++done, jobs.size(), job.tracker.c_str(),
                       job.sequence->name.c_str(),
                       randomised.at(job.tracker) ? (" seed " + std::to_string(job.seed)).c_str() : "", s.frames.size(),
                       s.fps);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (first_error.empty()) first_error = e.what();
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(a->jobs, int(jobs.size())); ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
    if (!first_error.empty()) throw Error(first_error);

    std::vector<Annotation> annotations;
    for (const auto& seq : sequences) annotations.push_back({seq.name, seq.groundtruth, seq.groundtruth_file, seq.attributes});
    std::vector<TrackerSummary> summaries;
    for (const auto& name : tracker_list) {
      TrackerResults results{name, false, {}};
      const int seeds = randomised[name] ? a->seeds : 1;
      std::vector<std::string> warnings;
      for (int s = 0; s < seeds; ++s) {
        SeedResults seed = score_result_files(result_dir(out, name, s), annotations, true, warnings);
        for (const auto& job : jobs)
          if (job.tracker == name && job.seed_index == s) seed.timing[job.sequence->name] = job.timing;
        results.seeds.push_back(std::move(seed));
      }
      summaries.push_back(summarize(results, annotations));
    }
    for (const auto& [name, dir] : externals) {
      std::vector<std::string> warnings;
      TrackerResults results{name, true, {score_result_files(dir, annotations, a->strict, warnings)}};
      for (const auto& w : warnings) std::fprintf(stderr, "ilnet: warning: %s\n", w.c_str());
      summaries.push_back(summarize(results, annotations));
    }
    write_text_file(out / "summary.json", summary_json(summaries, annotations));
    write_text_file(out / "summary.md", summary_markdown(summaries, annotations));
    write_plots(out / "plots", summaries, annotations);
    print_overall(summaries, annotations.size());
    std::printf("wrote %s, %s and %s\n", (out / "summary.json").c_str(), (out / "summary.md").c_str(),
                (out / "plots").c_str());
    return 0;
  };
}

}  // namespace ilnet::app
