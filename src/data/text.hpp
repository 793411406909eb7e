#pragma once
// Small text helpers shared by the readers (internal).
#include <string>
#include <vector>

namespace ilnet {

// Splits on commas, semicolons, spaces and tabs; empty fields are dropped.
std::vector<std::string> split_numbers_line(const std::string& line);
// A whole decimal number (digits, point, exponent) or NaN; hex, infinities,
// overflow and trailing garbage rejected.
bool parse_double(const std::string& token, double& value);
// Box coordinates beyond this many pixels are refused as absurd.
constexpr double kMaxCoordinate = 1e7;
std::string trim(const std::string& s);

}  // namespace ilnet
