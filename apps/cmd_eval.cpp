// `ilnet eval`: several trackers over a dataset, then scores, summary.json /
// summary.md and plots (see ilnet/evaluate.hpp).
#include <algorithm>
#include <cstdio>
#include <tuple>

#include <opencv2/core/utility.hpp>

#include "commands.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "ilnet/threads.hpp"
#include "ilnet/tracker.hpp"
#include "output.hpp"
#include "signals.hpp"

namespace ilnet::app {

namespace {

// "K/N" with 1 <= K <= N.
std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto k = slash == std::string::npos ? std::nullopt : whole_number(text.substr(0, slash));
  const auto n = slash == std::string::npos ? std::nullopt : whole_number(text.substr(slash + 1));
  if (!k || !n || *k < 1 || *n < 1 || *k > *n || *n > 100000)
    throw Error("--shard: expected K/N with 1 <= K <= N (e.g. 2/8), got '" + text + "'");
  return {int(*k), int(*n)};
}

}  // namespace

Command add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto trackers = std::make_shared<std::string>(default_tracker_name());
  auto sequences = std::make_shared<std::string>();
  auto external = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("eval_out");
  app.add_option("--dataset,-d", o->dataset, "Dataset folder (OTB, UAV123, LaSOT, GOT-10k, TrackingNet, VOT); with "
                 "--merge: the shards' own unless given");
  auto format = std::make_shared<std::string>("auto");
  app.add_option("--format", *format, "The dataset's layout: auto (detected), otb, uav123, lasot, got10k, trackingnet, "
                 "vot")->capture_default_str();
  app.add_option("--export", o->exports, "Also write the results in this server format under OUT/export/: got10k, "
                 "trackingnet (repeatable; a GOT-10k or TrackingNet dataset's own is always written)");
  app.add_option("--trackers", *trackers, "Trackers to run, comma-separated")->capture_default_str();
  app.add_option("--sequences", *sequences, "Only these sequences (comma-separated)");
  app.add_option("--out,-o", *out, "Output folder")->capture_default_str();
  app.add_option("--jobs,-j", o->jobs, "Sequences tracked in parallel")->capture_default_str()->check(positive_integer());
  app.add_option("--seeds", o->seeds, "Runs of each randomised tracker, seeds seed..seed+N-1")
      ->capture_default_str()
      ->check(positive_integer());
  app.add_option("--seed", o->first_seed, "First seed")->capture_default_str()->check(non_negative_integer());
  app.add_option("--backbone", o->backbone, "CNN trackers: backbone (see `ilnet models`)");
  app.add_option("--backbone-model", o->backbone_model, "CNN trackers: the backbone's model file");
  add_models_dir_option(app, o->models_dir);
  app.add_option("--external", *external, "NAME=DIR of published <Seq>.txt results to compare; repeatable");
  auto params = std::make_shared<std::vector<std::string>>();
  add_param_option(app, *params);
  auto threads = std::make_shared<ThreadSetting>();
  add_threads_option(app, *threads);  // divided among the jobs
  app.add_flag("--strict", o->strict, "An external result shorter than its ground truth, or missing a sequence, is an error");
  app.add_flag("--resume", o->resume, "Skip the runs whose files in --out are complete (a killed evaluation, restarted)");
  auto shard = std::make_shared<std::string>();
  app.add_option("--shard", *shard, "K/N: run only the K-th of N parts of the runs (balanced by frames); "
                                     "no summary (see --merge)");
  app.add_option("--merge", o->merge, "Shard --out folders (repeatable, or several): no tracking; the one summary "
                                      "of all their runs into --out");
  return [o, trackers, sequences, external, out, threads, params, shard, format] {
    if (o->merge.empty() && o->dataset.empty()) throw Error("--dataset: required (unless --merge)");
    o->format = parse_dataset_format(*format);
    if (!shard->empty()) std::tie(o->shard, o->shards) = parse_shard(*shard);
    use_threads(*threads);
    if (o->jobs > 1) cv::setNumThreads(1);  // OpenCV's pool: parallel over sequences, not inside a tracker
    o->params = parse_params(*params);
    o->threads = threads->threads;
    o->adaptive_threads = threads->adaptive;
    o->trackers = split_list(*trackers, "--trackers");
    o->sequences = split_list(*sequences, "--sequences");
    o->out = *out;
    for (const auto& spec : *external) {
      auto [name, dir] = split_assignment(spec, "--external", "NAME=DIR");
      o->external.push_back({std::move(name), std::move(dir)});
    }
    o->log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    o->stop = &stop_on_signals();
    const EvalReport report = run_evaluation(*o);
    if (report.interrupted_by) {
      std::fprintf(stderr, "ilnet: interrupted; the runs finished so far are in %s (--resume goes on), no summary written\n",
                   o->out.c_str());
      return exit_code_for_signal(report.interrupted_by);
    }
    if (o->shards > 1 && o->merge.empty()) {
      std::printf("wrote shard %d of %d to %s (merge the shards with --merge)\n", o->shard, o->shards, o->out.c_str());
      for (const auto& f : report.failed)
        std::fprintf(stderr, "ilnet: error: run %s on %s (seed %llu) failed: %s\n", f.tracker.c_str(),
                     f.sequence.c_str(), static_cast<unsigned long long>(f.seed), f.error.c_str());
      return report.failed.empty() ? 0 : 1;
    }
    print_overall(report.trackers, report.annotations);
    std::printf("wrote %s, %s and %s\n", (o->out / "summary.json").c_str(), (o->out / "summary.md").c_str(),
                (o->out / "plots").c_str());
    if (std::any_of(report.annotations.begin(), report.annotations.end(), [](const Annotation& a) { return !a.scored; }))
      std::printf("the dataset gives the first frame's box only: not scored here; submit %s to its server\n",
                  (o->out / "export").c_str());
    for (const auto& f : report.failed)
      std::fprintf(stderr, "ilnet: error: run %s on %s (seed %llu) failed: %s\n", f.tracker.c_str(), f.sequence.c_str(),
                   static_cast<unsigned long long>(f.seed), f.error.c_str());
    return report.failed.empty() ? 0 : 1;
  };
}

}  // namespace ilnet::app
