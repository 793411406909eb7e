// GOT-10k and TrackingNet result files from an evaluation's runs.
#include "result_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "ilnet/error.hpp"
#include "ilnet/output_files.hpp"
#include "run_files.hpp"

namespace fs = std::filesystem;

namespace ilnet::eval {

namespace {

struct ExportInfo {
  ExportFormat format;
  const char* name;
  DatasetFormat dataset;  // the benchmark whose server takes it
};

const ExportInfo kExports[] = {{ExportFormat::kGot10k, "got10k", DatasetFormat::kGot10k},
                               {ExportFormat::kTrackingNet, "trackingnet", DatasetFormat::kTrackingNet}};

std::string box_lines(const std::vector<Box>& boxes) {
  std::string text;
  for (const auto& b : boxes) text += format_file_box(b) + "\n";
  return text;
}

// A finished run's boxes, or why it cannot be exported.
struct ExportedRun {
  std::vector<Box> boxes;
  std::vector<double> frame_s;
  std::string problem;
};

ExportedRun read_finished_run(const RunFiles& files, std::size_t frames) {
  ExportedRun r;
  try {
    const StoredRun stored = read_run(files.stats);
    if (!stored.error.empty()) {
      r.problem = "failed (" + stored.error + ")";
      return r;
    }
    r.boxes = read_box_file(files.boxes);
    r.frame_s = stored.record.frame_s;
  } catch (const Error& e) {
    r.problem = e.what();
    return r;
  }
  if (r.boxes.size() != frames)
    r.problem = "has " + std::to_string(r.boxes.size()) + " boxes for " + std::to_string(frames) + " frames";
  return r;
}

}  // namespace

ExportFormat parse_export_format(const std::string& name) {
  std::string names;
  for (const auto& e : kExports) {
    if (name == e.name) return e.format;
    names += std::string(names.empty() ? "" : ", ") + e.name;
  }
  throw Error("--export: unknown result format '" + name + "' (known: " + names +
              "; the result folders themselves are the OTB / pysot format)");
}

std::string export_name(ExportFormat format) {
  for (const auto& e : kExports)
    if (e.format == format) return e.name;
  return "?";
}

std::vector<ExportFormat> exports_for(const std::vector<std::string>& named, DatasetFormat dataset) {
  std::vector<ExportFormat> out;
  for (const auto& name : named) {
    const ExportFormat f = parse_export_format(name);
    if (std::find(out.begin(), out.end(), f) != out.end()) throw Error("--export: '" + name + "' is named twice");
    out.push_back(f);
  }
  for (const auto& e : kExports)
    if (e.dataset == dataset && std::find(out.begin(), out.end(), e.format) == out.end()) out.push_back(e.format);
  return out;
}

fs::path export_dir(const fs::path& out, ExportFormat format) { return out / "export" / export_name(format); }

void export_results(const fs::path& out, ExportFormat format, const std::vector<RunKey>& runs,
                    const std::vector<fs::path>& dirs, std::vector<std::string>& warnings) {
  const fs::path root = export_dir(out, format);
  // (tracker, sequence) -> its runs by seed index
  std::map<std::pair<std::string, std::string>, std::map<int, std::size_t>> grouped;
  for (std::size_t i = 0; i < runs.size(); ++i) grouped[{runs[i].tracker, runs[i].sequence}][runs[i].seed_index] = i;
  for (const auto& [key, by_seed] : grouped) {
    const auto& [tracker, sequence] = key;
    const int repetitions = by_seed.rbegin()->first + 1;
    const std::size_t frames = runs[by_seed.begin()->second].frames;
    std::vector<std::vector<double>> times(std::size_t(repetitions), std::vector<double>(frames, 0.0));
    bool any = false;
    for (const auto& [seed_index, i] : by_seed) {
      if (format == ExportFormat::kTrackingNet && seed_index > 0) continue;  // the server takes one result
      const ExportedRun r = read_finished_run(run_files(dirs[i], sequence), frames);
      if (!r.problem.empty()) {
        warnings.push_back(export_name(format) + " export: " + runs[i].describe() + " left out: " + r.problem);
        continue;
      }
      any = true;
      if (format == ExportFormat::kTrackingNet) {
        write_text_file(root / tracker / (sequence + ".txt"), box_lines(r.boxes));
        continue;
      }
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "_%03d.txt", seed_index + 1);
      write_text_file(root / tracker / sequence / (sequence + suffix), box_lines(r.boxes));
      for (std::size_t f = 0; f < frames && f < r.frame_s.size(); ++f)
        times[std::size_t(seed_index)][f] = std::isnan(r.frame_s[f]) ? 0.0 : r.frame_s[f];
    }
    if (format != ExportFormat::kGot10k || !any) continue;
    std::string text;
    char cell[32];
    for (std::size_t f = 0; f < frames; ++f) {
      for (int s = 0; s < repetitions; ++s) {
        std::snprintf(cell, sizeof cell, "%s%.8f", s ? "," : "", times[std::size_t(s)][f]);
        text += cell;
      }
      text += "\n";
    }
    write_text_file(root / tracker / sequence / (sequence + "_time.txt"), text);
  }
}

}  // namespace ilnet::eval
