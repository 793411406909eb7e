#include "ilnet/box.hpp"

#include "ilnet/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ilnet {

double iou(const Box& a, const Box& b) {
  if (!a.valid() || !b.valid()) return 0;
  const double iw = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x);
  const double ih = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
  if (iw <= 0 || ih <= 0) return 0;
  const double inter = iw * ih;
  return inter / (a.area() + b.area() - inter);
}

double area_inside(const Box& b, int width, int height) {
  const double iw = std::min(b.x + b.w, double(width)) - std::max(b.x, 0.0);
  const double ih = std::min(b.y + b.h, double(height)) - std::max(b.y, 0.0);
  return (iw > 0 && ih > 0) ? iw * ih : 0;
}

static std::string format_number(double v) {
  char buf[64];
  // Fixed notation is exact for any coordinate a file may hold; a wilder
  // value (a tracker's overflow) is shown in scientific notation, not cut.
  std::snprintf(buf, sizeof buf, std::abs(v) < 1e15 ? "%.4f" : "%.6g", v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  if (s == "nan" || s == "-nan") s = "NaN";
  return s;
}

std::string format_box(const Box& b) {
  return format_number(b.x) + "," + format_number(b.y) + "," + format_number(b.w) + "," + format_number(b.h);
}

std::string format_file_box(const Box& b) { return format_box(to_otb(b)); }

}  // namespace ilnet
