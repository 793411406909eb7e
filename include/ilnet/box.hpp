#pragma once
// Axis-aligned boxes and the two coordinate conventions in use.
//
// ilnet::Box is in 0-based image coordinates: (x, y) is the top-left corner of
// the box, (w, h) its size, pixel (0, 0) is the top-left pixel. This is what the
// Tracker interface takes and returns.
//
// Box files (OTB groundtruth_rect.txt, results) are 1-based, as the OTB toolkit
// writes them: from_otb() / to_otb() convert. Scoring works on the file
// coordinates directly (see otb_eval.hpp).
#include <cmath>
#include <string>

namespace ilnet {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;

  double center_x() const { return x + w / 2; }
  double center_y() const { return y + h / 2; }
  double area() const { return w * h; }
  // Finite coordinates and a strictly positive size.
  bool valid() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(w) && std::isfinite(h) && w > 0 && h > 0;
  }
  bool operator==(const Box& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

// 1-based OTB file box -> 0-based image box, and back.
inline Box from_otb(const Box& b) { return {b.x - 1, b.y - 1, b.w, b.h}; }
inline Box to_otb(const Box& b) { return {b.x + 1, b.y + 1, b.w, b.h}; }

// Continuous intersection over union of two boxes; 0 when either is invalid.
double iou(const Box& a, const Box& b);

// Area of a box that lies inside a width x height image.
double area_inside(const Box& b, int width, int height);

// Throws ilnet::Error "what: box ..." unless `file_box`, in file coordinates
// (1-based, as a box file or --init writes it), is valid and overlaps a
// width x height frame. The message prints the box as the user wrote it.
void check_file_box(const Box& file_box, int width, int height, const std::string& what);

// "x,y,w,h" with up to 4 decimals and no trailing zeros (integers stay integers).
std::string format_box(const Box& b);

}  // namespace ilnet
