// `ilnet score`: OTB scoring of any tracker's result files.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "ilnet/ilnet.hpp"
#include "ilnet/report.hpp"
#include "output.hpp"
#include <opencv2/core.hpp>

namespace fs = std::filesystem;

namespace ilnet::app {

namespace {

struct ScoreArgs {
  std::string dataset, groundtruth;
  std::vector<std::string> results;
  std::string sequences;
  std::string format = "auto";
  std::string json, markdown, plots;
  bool strict = false, details = false, box_errors = false;
};

// "NAME=PATH" or "PATH" (the name is then the folder's or file's name).
std::pair<std::string, fs::path> named_path(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq != std::string::npos && eq > 0) return {spec.substr(0, eq), spec.substr(eq + 1)};
  fs::path p = spec;
  while (p.has_parent_path() && p.filename().empty()) p = p.parent_path();  // trailing slash
  return {p.stem().string(), spec};
}

}  // namespace

void print_overall(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations) {
  const std::size_t sequences = annotations.size();
  const bool norm = dataset_protocol(annotations) == Protocol::kPysot;
  const bool got = std::any_of(trackers.begin(), trackers.end(), [](const auto& t) { return bool(t.got10k); });
  std::printf("%-16s %7s %7s%s%s %8s   (%zu sequences)\n", "tracker", "AUC", "P@20", norm ? "  NPrecAUC" : "",
              got ? "      AO   SR0.5  SR0.75" : "", "fps", sequences);
  std::vector<const TrackerSummary*> order;
  for (const auto& t : trackers) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(), [](auto a, auto b) { return a->auc > b->auc; });
  for (const auto* t : order) {
    const std::string fps = t->fps ? cv::format("%.1f", *t->fps) : std::string("-");
    const auto score = [&](double v) { return t->scored ? cv::format("%7.4f", v) : std::string("      -"); };
    std::string extra;
    if (norm) extra += "   " + score(t->norm_precision_auc);
    if (got) extra += t->got10k ? cv::format(" %7.4f %7.4f %7.4f", t->got10k->ao, t->got10k->sr50, t->got10k->sr75)
                                : std::string("       -       -       -");
    std::printf("%-16s %s %s%s %8s\n", t->name.c_str(), score(t->auc).c_str(), score(t->precision20).c_str(),
                extra.c_str(), fps.c_str());
  }
}

Command add_score_command(CLI::App& app) {
  auto a = std::make_shared<ScoreArgs>();
  app.add_option("--dataset,-d", a->dataset,
                 "Ground truth: a dataset folder (OTB, UAV123, LaSOT, GOT-10k, TrackingNet, VOT), or the OTB toolkit "
                 "layout groundtruth/<Seq>/ + *meta*.json");
  app.add_option("--format", a->format, "The dataset's layout: auto (detected), otb, uav123, lasot, got10k, "
                 "trackingnet, vot")->capture_default_str();
  app.add_option("--groundtruth,-g", a->groundtruth, "One ground-truth file (with one result file)");
  app.add_option("--results,-r", a->results, "[NAME=]PATH: a folder of <Seq>.txt, or one file; repeatable")
      ->required();
  app.add_option("--sequences", a->sequences, "Only these sequences (comma-separated)");
  app.add_option("--json", a->json, "Write the scores as JSON (summary.json's format)");
  app.add_option("--markdown", a->markdown, "Write the scores as a Markdown report");
  app.add_option("--plots", a->plots, "Write success/precision plots (PNG) into this folder");
  app.add_flag("--strict", a->strict, "A result shorter than its ground truth, or missing a sequence, is an error");
  app.add_flag("--details", a->details, "Print per-sequence and per-attribute tables");
  app.add_flag("--box-errors", a->box_errors,
               "Print per sequence what the boxes' size and centre cost (the AUC with the truth's size, with the "
               "truth's centre) and their centre and size biases on the target");
  return [a] {
    std::vector<Annotation> annotations;
    if (!a->groundtruth.empty() == !a->dataset.empty()) throw Error("give exactly one of --dataset or --groundtruth");
    if (!a->groundtruth.empty()) {
      const fs::path gt = a->groundtruth;
      Annotation one;
      one.name = named_path(a->results.front()).first;
      one.groundtruth = read_box_file(gt);
      one.groundtruth_file = gt;
      annotations.push_back(std::move(one));
    } else {
      annotations = load_annotations(a->dataset, split_list(a->sequences, "--sequences"), parse_dataset_format(a->format));
    }
    std::vector<std::pair<std::string, fs::path>> named;
    std::vector<NamedPath> inputs = {{"--dataset", a->dataset}, {"--groundtruth", a->groundtruth}};
    for (const auto& spec : a->results) {
      named.push_back(named_path(spec));
      for (std::size_t i = 0; i + 1 < named.size(); ++i)
        if (named[i].first == named.back().first)
          throw Error("--results: the name '" + named.back().first + "' is given twice (name them: -r NAME=PATH)");
      inputs.push_back({"--results", named.back().second});
    }
    if (!a->plots.empty()) check_plot_folder(a->plots);
    check_output_paths({{"--json", a->json}, {"--markdown", a->markdown}, {"--plots", a->plots, true}}, inputs);
    std::vector<std::string> warnings;
    const auto summaries = score_results(named, annotations, a->strict, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "ilnet: warning: %s\n", w.c_str());
    if (a->details) std::fputs(summary_markdown(summaries, annotations).c_str(), stdout);
    else print_overall(summaries, annotations);
    if (a->box_errors) {
      std::vector<std::string> again;  // the same warnings as above
      std::fputs(("\n" + box_errors_markdown(named, annotations, a->strict, again)).c_str(), stdout);
    }
    if (!a->json.empty()) write_text_file(a->json, summary_json(summaries, annotations));
    if (!a->markdown.empty()) write_text_file(a->markdown, summary_markdown(summaries, annotations));
    if (!a->plots.empty()) write_plots(a->plots, summaries, annotations);
    return 0;
  };
}

}  // namespace ilnet::app
