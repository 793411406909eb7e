#pragma once
// Results in the formats the benchmarks' servers take (internal to
// ilnet_eval). The result folders themselves (<out>/<tracker>/<Seq>.txt,
// 1-based x,y,w,h) are already what pysot-toolkit and the OTB toolkit read.
#include <filesystem>
#include <string>
#include <vector>

#include "ilnet/data.hpp"
#include "shards.hpp"

namespace ilnet::eval {

enum class ExportFormat { kGot10k, kTrackingNet };

// "got10k", "trackingnet". Throws ilnet::Error listing them.
ExportFormat parse_export_format(const std::string& name);
std::string export_name(ExportFormat format);

// The exports an evaluation writes: `named` (CLI names, each once), plus the
// server format of the dataset's own benchmark (GOT-10k, TrackingNet).
std::vector<ExportFormat> exports_for(const std::vector<std::string>& named, DatasetFormat dataset);

// Where an export goes: <out>/export/<format>.
std::filesystem::path export_dir(const std::filesystem::path& out, ExportFormat format);

// Writes `format`'s files for `runs` (run i's files in dirs[i]) under
// export_dir(out, format):
// - got10k: <tracker>/<seq>/<seq>_001.txt, _002.txt, ... (one per seed, the
//   toolkit's repetitions) and <seq>_time.txt (a column of per-frame seconds
//   per repetition, 0 where a run is missing);
// - trackingnet: <tracker>/<seq>.txt of the first seed, to be zipped.
// A run that failed or is cut short is left out and named in `warnings`.
// Throws ilnet::Error naming a file that cannot be read or written.
void export_results(const std::filesystem::path& out, ExportFormat format, const std::vector<RunKey>& runs,
                    const std::vector<std::filesystem::path>& dirs, std::vector<std::string>& warnings);

}  // namespace ilnet::eval
