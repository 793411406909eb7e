#pragma once
// Scoring many trackers over a dataset: result files in, summary.json,
// summary.md and OTB-style plots out. Used by `ilnet score` and `ilnet eval`.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ilnet/data.hpp"
#include "ilnet/otb_eval.hpp"

namespace ilnet {

// Timing of one tracker run over one sequence.
struct RunTiming {
  std::size_t frames = 0;
  double tracking_s = 0;     // frames 2..N
  double first_frame_s = 0;
  std::map<std::string, double> stage_s;  // the tracker's per-stage seconds (StageTimes)
};

// One seed's results of one tracker: per sequence, its score and (for our own
// runs) its timing.
struct SeedResults {
  std::map<std::string, SequenceScore> scores;
  std::map<std::string, RunTiming> timing;
};

struct TrackerResults {
  std::string name;
  bool external = false;            // published results, no timing
  std::vector<SeedResults> seeds;   // at least one
};

// A run of an evaluation that stopped on an error.
struct FailedRun {
  std::string tracker, sequence;
  std::uint64_t seed = 0;
  std::string error;
};

struct SequenceSummary {
  double auc = 0, precision20 = 0;  // mean over seeds
  std::size_t frames = 0;
  std::optional<double> fps;
};

struct TrackerSummary {
  std::string name;
  bool external = false;
  Curves curves;                    // dataset curves, mean over seeds
  double auc = 0, auc_std = 0, precision20 = 0;
  std::optional<double> fps;        // frames 2..N over their time, all sequences and seeds
  std::size_t seeds = 1;
  std::map<std::string, SequenceSummary> sequences;
  std::map<std::string, Curves> attributes;  // attribute code -> curves over its sequences
  // Per-stage seconds per frame (frames 2..N), except "first_frame_training":
  // seconds per sequence. Empty for trackers without stage timers.
  std::map<std::string, double> stage_s;
};

// Reads `<dir>/<Seq>.txt` for each annotation (or `dir` itself when it is a
// file and there is one annotation). Throws ilnet::Error naming the file for a
// missing file, a malformed line, or a result longer than its ground truth; a
// shorter one is scored with failures (OTB rule) and reported in `warnings`,
// or is an error when `strict`.
SeedResults score_result_files(const std::filesystem::path& dir, const std::vector<Annotation>& annotations,
                               bool strict, std::vector<std::string>& warnings);

TrackerSummary summarize(const TrackerResults& results, const std::vector<Annotation>& annotations);

// OTB attribute code -> its name ("SV" -> "Scale Variation").
std::string attribute_name(const std::string& code);

// summary.json / summary.md contents.
// `failed` lists runs that stopped on an error (eval); they are shown first.
std::string summary_json(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations,
                         const std::vector<FailedRun>& failed = {});
std::string summary_markdown(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations,
                             const std::vector<FailedRun>& failed = {});

// Throws ilnet::Error unless `dir` can hold plots (no control characters in
// its name: it is written into gnuplot scripts).
void check_plot_folder(const std::filesystem::path& dir);

// success.png, precision.png and success_<ATTR>.png in `dir` (gnuplot, with
// the .dat and .gp files beside them). Throws ilnet::Error if gnuplot fails
// or leaves a PNG incomplete (which is then removed).
void write_plots(const std::filesystem::path& dir, const std::vector<TrackerSummary>& trackers,
                 const std::vector<Annotation>& annotations);

}  // namespace ilnet
