#pragma once
// Small text helpers shared by the readers (internal).
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "ilnet/box.hpp"

namespace ilnet {

// Splits on commas, semicolons, spaces and tabs; empty fields are dropped.
std::vector<std::string> split_numbers_line(const std::string& line);
// A whole decimal number (digits, point, exponent) or NaN; hex, infinities,
// overflow and trailing garbage rejected.
bool parse_double(const std::string& token, double& value);
// Box coordinates beyond this many pixels are refused as absurd.
constexpr double kMaxCoordinate = 1e7;
// The box-file parser behind read_box_file; `file` names the input in errors.
std::vector<Box> read_boxes(std::istream& in, const std::filesystem::path& file);
std::string trim(const std::string& s);

}  // namespace ilnet
