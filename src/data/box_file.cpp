#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "text.hpp"

namespace fs = std::filesystem;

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

// Decimal only: [sign] digits [. digits] [e [sign] digits], or NaN. strtod
// alone would also take hex ("0x10"), "inf" and "nan(...)".
static bool is_decimal_number(const std::string& t) {
  std::size_t i = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i - from;
  };
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') ++i, mantissa += digits();
  if (!mantissa) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == t.size();
}

bool parse_double(const std::string& token, double& value) {
  std::string lower = token;
  for (char& c : lower) c = char(std::tolower((unsigned char)c));
  if (lower == "nan" || lower == "-nan" || lower == "+nan") {
    value = std::nan("");
    return true;
  }
  if (!is_decimal_number(token)) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && errno != ERANGE && std::isfinite(value);
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// A token as the user wrote it, cut for a one-line message, control
// characters shown as '?'.
static std::string shorten(const std::string& token) {
  std::string s = token.size() > 40 ? token.substr(0, 37) + "..." : token;
  for (char& c : s)
    if ((unsigned char)c < 0x20 || c == 0x7f) c = '?';
  return s;
}

// Parses one line of 4 (x,y,w,h) or 8 (polygon) numbers. Returns an empty
// string on success, else what is wrong.
static std::string parse_box_tokens(const std::vector<std::string>& tokens, Box& box) {
  if (tokens.size() != 4 && tokens.size() != 8)
    return "expected 4 numbers (x,y,w,h) or 8 (a polygon), found " + std::to_string(tokens.size()) + " fields";
  std::vector<double> v(tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    if (!parse_double(tokens[i], v[i])) return "'" + shorten(tokens[i]) + "' is not a number";
    if (std::abs(v[i]) > kMaxCoordinate)
      return "'" + shorten(tokens[i]) + "' is out of range (coordinates are at most 1e7 pixels)";
  }
  if (tokens.size() == 4) {
    box = {v[0], v[1], v[2], v[3]};
  } else {
    const double x0 = std::min({v[0], v[2], v[4], v[6]}), x1 = std::max({v[0], v[2], v[4], v[6]});
    const double y0 = std::min({v[1], v[3], v[5], v[7]}), y1 = std::max({v[1], v[3], v[5], v[7]});
    box = {x0, y0, x1 - x0, y1 - y0};
  }
  return {};
}

static std::vector<Box> read_boxes(std::istream& in, const fs::path& file) {
  std::vector<Box> boxes;
  std::string line;
  std::size_t line_no = 0, first_blank = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // A UTF-8 byte order mark, as Windows editors write one.
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string text = trim(line);
    if (text.empty()) {
      if (!first_blank) first_blank = line_no;
      continue;
    }
    if (first_blank) fail(file, first_blank, "blank line inside the box list");
    Box box;
    const std::string problem = parse_box_tokens(split_numbers_line(text), box);
    if (!problem.empty()) fail(file, line_no, problem);
    boxes.push_back(from_otb(box));
  }
  if (in.bad()) fail(file, "read error");
  if (boxes.empty()) fail(file, "contains no boxes");
  return boxes;
}

std::vector<Box> read_box_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such file");
  if (fs::is_directory(file, ec)) fail(file, "is a folder, expected a box file");
  std::ifstream in(file);
  if (!in) fail(file, "cannot be opened for reading");
  return read_boxes(in, file);
}

Box parse_box(const std::string& text, const std::string& what) {
  Box box;
  const auto tokens = split_numbers_line(trim(text));
  if (tokens.size() != 4) throw Error(what + ": expected x,y,w,h, got '" + shorten(text) + "'");
  const std::string problem = parse_box_tokens(tokens, box);
  if (!problem.empty()) throw Error(what + ": " + problem);
  return from_otb(box);
}

}  // namespace ilnet
