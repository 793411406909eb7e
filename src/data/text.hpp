#pragma once
// Small text helpers shared by the readers (internal).
#include <string>
#include <vector>

namespace ilnet {

// Splits on commas, semicolons, spaces and tabs; empty fields are dropped.
std::vector<std::string> split_numbers_line(const std::string& line);
// Whole-token strtod; NaN accepted, infinities and trailing garbage rejected.
bool parse_double(const std::string& token, double& value);
std::string trim(const std::string& s);

}  // namespace ilnet
