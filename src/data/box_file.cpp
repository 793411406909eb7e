#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "text.hpp"

namespace ilnet {

std::vector<std::string> split_numbers_line(const std::string& line) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : line) {
    if (c == ',' || c == ' ' || c == '\t' || c == ';') {
      if (!current.empty()) tokens.push_back(current), current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) tokens.push_back(current);
  return tokens;
}

bool parse_double(const std::string& token, double& value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size() || errno == ERANGE) return false;
  return !std::isinf(value);
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Parses one line of 4 (x,y,w,h) or 8 (polygon) numbers. Returns an empty
// string on success, else what is wrong.
static std::string parse_box_tokens(const std::vector<std::string>& tokens, Box& box) {
  if (tokens.size() != 4 && tokens.size() != 8)
    return "expected 4 numbers (x,y,w,h) or 8 (a polygon), found " + std::to_string(tokens.size()) + " fields";
  std::vector<double> v(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i)
    if (!parse_double(tokens[i], v[i])) return "'" + tokens[i] + "' is not a number";
  if (tokens.size() == 4) {
    box = {v[0], v[1], v[2], v[3]};
  } else {
    const double x0 = std::min({v[0], v[2], v[4], v[6]}), x1 = std::max({v[0], v[2], v[4], v[6]});
    const double y0 = std::min({v[1], v[3], v[5], v[7]}), y1 = std::max({v[1], v[3], v[5], v[7]});
    box = {x0, y0, x1 - x0, y1 - y0};
  }
  return {};
}

std::vector<Box> read_box_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such file");
  if (fs::is_directory(file, ec)) fail(file, "is a folder, expected a box file");
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  std::vector<Box> boxes;
  std::string line;
  std::size_t line_no = 0, first_blank = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string text = trim(line);
    if (text.empty()) {
      if (!first_blank) first_blank = line_no;
      continue;
    }
    if (first_blank) fail(file, first_blank, "blank line inside the box list");
    Box box;
    const std::string problem = parse_box_tokens(split_numbers_line(text), box);
    if (!problem.empty()) fail(file, line_no, problem);
    boxes.push_back(box);
  }
  if (in.bad()) fail(file, "read error");
  if (boxes.empty()) fail(file, "contains no boxes");
  return boxes;
}

Box parse_box(const std::string& text, const std::string& what) {
  Box box;
  const auto tokens = split_numbers_line(trim(text));
  if (tokens.size() != 4) throw Error(what + ": expected x,y,w,h, got '" + text + "'");
  const std::string problem = parse_box_tokens(tokens, box);
  if (!problem.empty()) throw Error(what + ": " + problem);
  return box;
}

}  // namespace ilnet
