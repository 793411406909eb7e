#pragma once
// Printing and writing reports, shared by `score` and `eval`.
#include <filesystem>
#include <string>
#include <vector>

#include "ilnet/report.hpp"

namespace ilnet::app {

// The overall table: tracker, AUC, P@20, fps, best first.
void print_overall(const std::vector<TrackerSummary>& trackers, std::size_t sequences);
// Writes text to a file, creating its folder. Throws ilnet::Error naming it.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace ilnet::app
