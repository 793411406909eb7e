#pragma once
// Scoring many trackers over a dataset: result files in, summary.json,
// summary.md and OTB-style plots out. Used by `ilnet score` and `ilnet eval`.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ilnet/data.hpp"
#include "ilnet/otb_eval.hpp"

namespace ilnet {

// One tracker run over one sequence: its timing and what the tracker said of
// each frame.
struct RunRecord {
  std::size_t frames = 0;
  double tracking_s = 0;     // frames 2..N
  double first_frame_s = 0;
  std::map<std::string, double> stage_s;  // the tracker's per-stage seconds (StageTimes)
  std::vector<double> scores;  // per frame (frame k at k - 1); NaN where the tracker gave none
  std::vector<bool> located;   // per frame; empty when not recorded
  std::vector<double> frame_s; // per frame: init (frame 1) or update seconds; NaN where not recorded
};

// One seed's results of one tracker: per sequence, its score and (for our own
// runs) its run record. External results may lack sequences.
struct SeedResults {
  std::map<std::string, SequenceScore> scores;
  std::map<std::string, RunRecord> runs;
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

// Where a run first lost the target: the first frame (1-based index in the
// sequence, frames 2..N with a valid ground truth) whose overlap is 0, and
// the tracker's score there.
struct FirstFailure {
  std::size_t frame = 0;  // 0: the overlap never fell to 0
  std::optional<double> score;
};

struct SequenceSummary {
  bool scored = true;               // false: run on a sequence without ground truth (timing only)
  double auc = 0, precision20 = 0;  // mean over seeds
  double norm_precision_auc = 0;    // mean over seeds (reported for LaSOT and TrackingNet)
  std::optional<double> ao;         // GOT-10k: the sequence's average overlap, mean over seeds
  double auc_seed_std = 0;          // sample std of this sequence's AUC over the seeds (0 for one seed)
  std::size_t frames = 0;
  std::optional<double> fps;
  std::optional<double> lost_frames;       // frames the tracker flagged lost, mean over seeds (own runs)
  std::optional<double> reacquisitions;    // located frames right after a lost one, mean over seeds (own runs)
  std::vector<FirstFailure> first_failure;  // per seed (own runs)
};

struct TrackerSummary {
  std::string name;
  bool external = false;
  // False when no sequence had ground truth to score by (a test split:
  // the accuracy fields are then 0 and only the timing counts).
  bool scored = true;
  Curves curves;                    // dataset curves, mean over seeds
  double auc = 0, auc_std = 0, precision20 = 0;  // auc_std: over the seeds' dataset AUCs
  double norm_precision_auc = 0;    // LaSOT's normalised precision AUC over [0, 0.5]
  std::optional<Got10kMeasures> got10k;  // GOT-10k's AO, SR@0.5, SR@0.75 (mean over seeds)
  double sequence_seed_std = 0;     // mean over the sequences of their AUC's seed std
  std::optional<double> lost_frames;  // frames flagged lost over the dataset, mean over seeds (own runs)
  std::optional<double> reacquisitions;  // located frames right after a lost one, likewise
  // How well the per-frame score separates frames on the target (overlap > 0)
  // from frames off it (overlap 0), over frames 2..N with a valid ground
  // truth: the ROC AUC (0.5: no better than chance), and the fractions of
  // each kind the `located` flag gets right. Empty without scores or without
  // frames of both kinds.
  std::optional<double> confidence_roc_auc, located_on_target, lost_off_target;
  std::vector<std::string> missing_sequences;  // external results without these (scored on the others)
  std::optional<double> fps;        // frames 2..N over their time, all sequences and seeds
  std::size_t seeds = 1;
  std::map<std::string, SequenceSummary> sequences;
  std::map<std::string, Curves> attributes;  // attribute code -> curves over its sequences
  // Per-stage seconds per frame (frames 2..N), except the first frame's
  // (stage::per_sequence()): seconds per sequence. Empty for trackers
  // without stage timers.
  std::map<std::string, double> stage_s;
};

// Reads `<dir>/<Seq>.txt` for each annotation that is `scored` (or `dir`
// itself when it is a file and there is one annotation), scored by
// scoring_rules(). Throws ilnet::Error naming the file for a
// malformed line or a result longer than its ground truth; a shorter one is
// scored with failures (OTB rule) and reported in `warnings`, or is an error
// when `strict`. A missing file is an error when `strict` or when no
// sequence has one; otherwise the sequence is left out (and named in
// `warnings`): published results often lack a sequence or two.
SeedResults score_result_files(const std::filesystem::path& dir, const std::vector<Annotation>& annotations,
                               bool strict, std::vector<std::string>& warnings);
// The result boxes that score_result_files() scores, by sequence name, read
// and checked as it says (the same errors and warnings).
std::map<std::string, std::vector<Box>> read_result_files(const std::filesystem::path& dir,
                                                          const std::vector<Annotation>& annotations, bool strict,
                                                          std::vector<std::string>& warnings);

// How the toolkit of the annotation's dataset scores it (otb_eval.hpp):
// LaSOT and TrackingNet by pysot's rules, GOT-10k by got10k-toolkit's, the
// others by OTB's.
ScoringRules scoring_rules(const Annotation& annotation);
// The protocol of a dataset's annotations (one layout for all; kOtb when
// there are none).
Protocol dataset_protocol(const std::vector<Annotation>& annotations);

// Requires: every seed scores the same sequences, each one of `annotations`
// (sequences not `scored` have run records only).
TrackerSummary summarize(const TrackerResults& results, const std::vector<Annotation>& annotations);

// What `ilnet score` does: each named result folder (or file) scored
// (score_result_files) and summarised against the annotations, in order.
// Warnings of all of them are appended to `warnings`.
std::vector<TrackerSummary> score_results(const std::vector<std::pair<std::string, std::filesystem::path>>& results,
                                          const std::vector<Annotation>& annotations, bool strict,
                                          std::vector<std::string>& warnings);

// The ROC AUC of scores separating positives (second = true) from negatives:
// the probability that a random positive scores above a random negative,
// ties counting half. Empty without both kinds.
std::optional<double> roc_auc(std::vector<std::pair<double, bool>> samples);

// The attribute codes of the annotations, sorted, each once.
std::vector<std::string> attribute_codes(const std::vector<Annotation>& annotations);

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
