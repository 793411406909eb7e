#pragma once
// Axis-aligned boxes.
//
// ilnet::Box is always in 0-based image coordinates: (x, y) is the top-left
// corner of the box, (w, h) its size, pixel (0, 0) is the top-left pixel. Every
// Box of the API is in it: the Tracker interface, the run loop, ground truth
// and results read from files, scoring.
//
// Box files (OTB groundtruth_rect.txt, results) and --init are 1-based, as the
// OTB toolkit writes them: read_box_file() / parse_box() convert on reading,
// format_file_box() on writing, and messages print boxes as files write them.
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

// The box of size (w, h) centred at (cx, cy).
inline Box box_at_centre(double cx, double cy, double w, double h) { return {cx - w / 2, cy - h / 2, w, h}; }

// 1-based OTB file box -> 0-based image box, and back.
inline Box from_otb(const Box& b) { return {b.x - 1, b.y - 1, b.w, b.h}; }
inline Box to_otb(const Box& b) { return {b.x + 1, b.y + 1, b.w, b.h}; }

// Continuous intersection over union of two boxes; 0 when either is invalid.
double iou(const Box& a, const Box& b);

// Area of a box that lies inside a width x height image.
double area_inside(const Box& b, int width, int height);

// "x,y,w,h" with up to 4 decimals and no trailing zeros (integers stay integers).
std::string format_box(const Box& b);

// format_box(to_otb(b)): the line a box file holds for b.
std::string format_file_box(const Box& b);

}  // namespace ilnet
