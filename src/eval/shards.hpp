#pragma once
// Splitting an evaluation's runs into shards and putting them back together
// (internal to ilnet_eval): the deterministic partition, and the manifest
// each shard leaves beside its results (shard-K-of-N.json).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ilnet/evaluate.hpp"

namespace ilnet::eval {

// One run of an evaluation.
struct RunKey {
  std::string tracker;
  int seed_index = 0;
  std::uint64_t seed = 0;
  std::string sequence;
  std::size_t frames = 0;  // its weight in the partition
  bool same_run(const RunKey& o) const {
    return tracker == o.tracker && seed_index == o.seed_index && seed == o.seed && sequence == o.sequence;
  }
  std::string describe() const;  // "ilnet seed 3 Couple"
};

// Throws ilnet::Error unless 1 <= k <= n.
void check_shard(int k, int n);

// The indices of the runs shard k (1..n) runs, in their order: the runs are
// dealt out longest first (frames, then their order) each to the shard with
// the fewest frames so far (the lowest-numbered of equals), so that the
// shards' frame counts differ by at most one run's. The same runs always
// give the same partition.
std::vector<std::size_t> shard_runs(const std::vector<RunKey>& runs, int k, int n);

// What the shards of one evaluation must agree on: the dataset, the
// sequences, the trackers and their seeds, backbone and parameters.
nlohmann::json eval_config(const EvalOptions& o, DatasetFormat format, const std::vector<std::string>& sequences);

// <out>/shard-K-of-N.json.
std::filesystem::path manifest_path(const std::filesystem::path& out, int k, int n);

// Writes the manifest of shard k of n: its config, its runs, and whether they
// are all written (false when the shard starts, true when it ends).
void write_manifest(const std::filesystem::path& out, int k, int n, const nlohmann::json& config,
                    const std::vector<RunKey>& runs, bool complete);

struct Manifest {
  std::filesystem::path dir, file;
  int shard = 1, shards = 1;
  bool complete = false;
  nlohmann::json config;
  std::vector<RunKey> runs;
};

// One manifest. Throws ilnet::Error naming the file when it is malformed.
Manifest read_manifest(const std::filesystem::path& file);

// Every shard-*-of-*.json in `dir`. Throws ilnet::Error naming the file for
// a malformed one, and the folder when it holds none.
std::vector<Manifest> read_manifests(const std::filesystem::path& dir);

// Checks that `manifests` are the n shards of one evaluation, each once and
// complete, and
// that together they hold each of `expected` exactly once. Returns, for each
// expected run, the manifest that holds it. Throws ilnet::Error naming the
// file (or the shard) that is missing, repeated or foreign.
std::vector<const Manifest*> match_runs(const std::vector<Manifest>& manifests, const std::vector<RunKey>& expected);

}  // namespace ilnet::eval
