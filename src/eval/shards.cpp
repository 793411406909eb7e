#include "shards.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <numeric>
#include <regex>
#include <sstream>

#include "ilnet/error.hpp"
#include "ilnet/output_files.hpp"

namespace ilnet::eval {

namespace fs = std::filesystem;

std::string RunKey::describe() const {
  return tracker + " seed " + std::to_string(seed) + " " + sequence;
}

void check_shard(int k, int n) {
  if (n < 1 || k < 1 || k > n) throw Error("--shard: K/N needs 1 <= K <= N, got " + std::to_string(k) + "/" + std::to_string(n));
}

std::vector<std::size_t> shard_runs(const std::vector<RunKey>& runs, int k, int n) {
  check_shard(k, n);
  std::vector<std::size_t> order(runs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return runs[a].frames > runs[b].frames; });
  std::vector<std::size_t> load(std::size_t(n), 0), mine;
  for (std::size_t i : order) {
    const std::size_t to = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
    load[to] += runs[i].frames;
    if (int(to) == k - 1) mine.push_back(i);
  }
  std::sort(mine.begin(), mine.end());
  return mine;
}

nlohmann::json eval_config(const EvalOptions& o, DatasetFormat format, const std::vector<std::string>& sequences) {
  return {{"dataset", fs::absolute(o.dataset).lexically_normal().string()},
          {"format", format_name(format)},
          {"sequences", sequences},
          {"trackers", o.trackers},
          {"seeds", o.seeds},
          {"first_seed", o.first_seed},
          {"backbone", o.backbone},
          {"backbone_model", o.backbone_model},
          {"params", o.params}};
}

fs::path manifest_path(const fs::path& out, int k, int n) {
  return out / ("shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".json");
}

void write_manifest(const fs::path& out, int k, int n, const nlohmann::json& config, const std::vector<RunKey>& runs,
                    bool complete) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : runs)
    list.push_back({{"tracker", r.tracker}, {"seed_index", r.seed_index}, {"seed", r.seed}, {"sequence", r.sequence},
                    {"frames", r.frames}});
  const nlohmann::json j = {{"shard", k}, {"shards", n}, {"complete", complete}, {"config", config}, {"runs", list}};
  write_text_file(manifest_path(out, k, n), j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

Manifest read_manifest(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::stringstream text;
  text << in.rdbuf();
  Manifest m;
  m.file = file;
  m.dir = file.parent_path();
  try {
    const auto j = nlohmann::json::parse(text.str());
    m.shard = j.at("shard").get<int>();
    m.shards = j.at("shards").get<int>();
    m.complete = j.at("complete").get<bool>();
    m.config = j.at("config");
    if (!m.config.is_object()) throw std::runtime_error("config");
    for (const auto& r : j.at("runs"))
      m.runs.push_back({r.at("tracker").get<std::string>(), r.at("seed_index").get<int>(),
                        r.at("seed").get<std::uint64_t>(), r.at("sequence").get<std::string>(),
                        r.at("frames").get<std::size_t>()});
  } catch (const std::exception&) {
    fail(file, "is not a shard manifest of ilnet eval (shard, shards, config, runs)");
  }
  if (m.shards < 1 || m.shard < 1 || m.shard > m.shards) fail(file, "names an impossible shard");
  return m;
}

std::vector<Manifest> read_manifests(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such folder (--merge)");
  static const std::regex name(R"(shard-[0-9]+-of-[0-9]+\.json)");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (std::regex_match(entry.path().filename().string(), name)) files.push_back(entry.path());
  if (files.empty()) fail(dir, "holds no shard-K-of-N.json (not the --out of an `ilnet eval --shard`)");
  std::sort(files.begin(), files.end());
  std::vector<Manifest> out;
  for (const auto& f : files) out.push_back(read_manifest(f));
  return out;
}

std::vector<const Manifest*> match_runs(const std::vector<Manifest>& manifests, const std::vector<RunKey>& expected) {
  const Manifest& first = manifests.front();
  std::map<int, const Manifest*> by_shard;
  for (const auto& m : manifests) {
    if (m.shards != first.shards)
      fail(m.file, "is one of " + std::to_string(m.shards) + " shards, " + first.file.string() + " one of " +
                       std::to_string(first.shards));
    if (m.config != first.config)
      fail(m.file, "belongs to another evaluation than " + first.file.string() +
                       " (dataset, sequences, trackers, seeds or parameters differ)");
    if (!m.complete) fail(m.file, "belongs to a shard that did not finish (run it again, with --resume)");
    const auto [at, added] = by_shard.emplace(m.shard, &m);
    if (!added) fail(m.file, "repeats shard " + std::to_string(m.shard) + " of " + at->second->file.string());
  }
  for (int k = 1; k <= first.shards; ++k)
    if (!by_shard.count(k))
      throw Error("--merge: shard " + std::to_string(k) + " of " + std::to_string(first.shards) +
                  " is missing (no folder holds " + manifest_path("", k, first.shards).string() + ")");
  std::vector<const Manifest*> owner(expected.size(), nullptr);
  for (const auto& m : manifests)
    for (const auto& run : m.runs) {
      const auto it = std::find_if(expected.begin(), expected.end(), [&](const RunKey& e) { return e.same_run(run); });
      if (it == expected.end()) fail(m.file, "holds a run the evaluation does not have: " + run.describe());
      const Manifest*& slot = owner[std::size_t(it - expected.begin())];
      if (slot) fail(m.file, "repeats the run " + run.describe() + " of " + slot->file.string());
      slot = &m;
    }
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (!owner[i]) throw Error("--merge: no shard ran " + expected[i].describe());
  return owner;
}

}  // namespace ilnet::eval
