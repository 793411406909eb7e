#pragma once
// Printing reports, shared by `score` and `eval`.
#include <filesystem>
#include <string>
#include <vector>

#include "ilnet/report.hpp"

namespace ilnet::app {

// The overall table: tracker, AUC, P@20, fps, best first.
void print_overall(const std::vector<TrackerSummary>& trackers, const std::vector<Annotation>& annotations);

}  // namespace ilnet::app
