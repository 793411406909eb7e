#pragma once
// What `ilnet eval` and `ilnet eval --merge` share (internal to ilnet_eval):
// the list of an evaluation's runs, and its report built from the runs'
// files wherever they lie.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "ilnet/evaluate.hpp"
#include "ilnet/output_files.hpp"
#include "shards.hpp"

namespace ilnet::eval {

// Runs of each tracker: `seeds` for the randomised ones, else 1.
std::map<std::string, int> seeds_of_trackers(const std::vector<std::string>& trackers, int seeds);

// Every run of the evaluation, in order: trackers, their seeds, sequences.
std::vector<RunKey> all_runs(const std::vector<std::string>& trackers, const std::map<std::string, int>& seeds_of,
                             std::uint64_t first_seed, const std::vector<Annotation>& annotations);

// Summaries of the published results of o.external (warnings to o.log).
std::vector<TrackerSummary> external_summaries(const EvalOptions& o, const std::vector<Annotation>& annotations);

// The report of `runs` from their files, run i's in the result folder
// dirs[i]: a run whose stats carry an error is a failed run, its boxes so far
// scored with the rest as failures. Throws ilnet::Error naming a missing or
// malformed file.
EvalReport report_from_files(const std::vector<RunKey>& runs, const std::vector<std::filesystem::path>& dirs,
                             const std::vector<std::string>& trackers, const std::map<std::string, int>& seeds_of,
                             std::vector<Annotation> annotations, const std::vector<TrackerSummary>& external);

// In the report's order: tracker, seed, sequence.
void sort_failed(std::vector<FailedRun>& failed);

// The summary's outputs under `out` (for check_output_paths), and writing them.
std::vector<NamedPath> summary_outputs(const std::filesystem::path& out);
void write_report(const std::filesystem::path& out, const EvalReport& report);

// The exports of the evaluation (result_export.hpp: exports_for(o.exports,
// format)), and writing them from the runs' files; what is left out goes to
// o.log.
std::vector<NamedPath> export_outputs(const EvalOptions& o, DatasetFormat format);
void write_exports(const EvalOptions& o, DatasetFormat format, const std::vector<RunKey>& runs,
                   const std::vector<std::filesystem::path>& dirs);

// The annotations of the dataset's sequences, loaded once.
std::vector<Annotation> annotations_of(const std::vector<Sequence>& sequences);

}  // namespace ilnet::eval
