#pragma once
// The files of one evaluation run (tracker, seed, sequence), how they are
// committed, and what can be read back from them (internal to ilnet_eval).
//
// A run writes <Seq>.txt.part and <Seq>.stats.json.part while it goes; when
// it ends (normally or on an error) the boxes are renamed to <Seq>.txt and
// then the stats to <Seq>.stats.json, which marks the run as written. A run
// stopped by a signal, or killed, leaves only .part files, so that neither a
// resumed evaluation nor a merge takes it for a finished one.
#include <cstdint>
#include <filesystem>
#include <string>

#include "ilnet/report.hpp"

namespace ilnet::eval {

struct RunFiles {
  std::filesystem::path boxes, stats;  // the final names
  std::filesystem::path boxes_part() const { return boxes.string() + ".part"; }
  std::filesystem::path stats_part() const { return stats.string() + ".part"; }
};

// The files of `sequence` in a tracker's (seed's) result folder.
RunFiles run_files(const std::filesystem::path& dir, const std::string& sequence);

// Removes the run's files, final and .part (a run about to be redone must
// leave nothing of an earlier attempt to be taken for its own). Throws
// ilnet::Error naming the file.
void forget_run(const RunFiles& f);

// Writes the .part stats of a run that failed before it started tracking
// (its tracker or frames could not be opened): no frames, and `error`.
void write_failed_run(const RunFiles& f, const std::string& tracker, const std::string& input, std::uint64_t seed,
                      const std::string& error);

// Renames the .part files to the final names, the stats last. Throws
// ilnet::Error naming the file.
void commit_run(const RunFiles& f);

// What a written run's stats file says: its record, and the error it stopped
// on (empty for a run that ended normally).
struct StoredRun {
  RunRecord record;
  std::string error;
  std::uint64_t seed = 0;  // as recorded
  std::string input;       // the sequence folder, as recorded
};

// Throws ilnet::Error naming the file when it is missing or is not a stats
// file of `ilnet track` / `ilnet eval` (or belongs to an interrupted run).
StoredRun read_run(const std::filesystem::path& stats);

// True when the run is written and whole: its stats read, it ended without
// an error, they record this seed and input, and both its stats and its
// boxes cover `frames` frames.
bool run_complete(const RunFiles& f, std::size_t frames, std::uint64_t seed, const std::string& input);

}  // namespace ilnet::eval
