// What ilnet eval reads back from disk: a run's stats file (--resume, the
// report, --merge) and, after a line "--manifest--", a shard manifest.
#include <filesystem>

#include "eval/run_files.hpp"
#include "eval/shards.hpp"
#include "fuzz_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(eval_files) {
  const fs::path dir = fuzz::scratch() / "eval";
  const auto [stats, manifest] = fuzz::split_at(fuzz::as_text(data, size), "\n--manifest--\n");
  std::error_code ec;
  fs::remove_all(dir, ec);
  fuzz::write_bytes(dir / "S.stats.json", stats);
  try {
    const eval::StoredRun run = eval::read_run(dir / "S.stats.json");
    if (run.record.frames != run.record.scores.size() || run.record.located.size() != run.record.frames)
      fuzz::violation("a stats file read into a record whose frames, scores and flags disagree");
  } catch (const Error& e) {
    fuzz::check_error(e, dir);
  }
  if (manifest.empty()) return 0;
  fuzz::write_bytes(dir / "shard-1-of-2.json", manifest);
  try {
    for (const auto& m : eval::read_manifests(dir))
      if (m.shard < 1 || m.shard > m.shards || !m.config.is_object())
        fuzz::violation("a manifest read with an impossible shard or no config");
  } catch (const Error& e) {
    fuzz::check_error(e, dir);
  }
  return 0;
}
