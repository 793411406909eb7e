#include "score_map_image.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ilnet/error.hpp"

namespace ilnet {

std::optional<std::pair<double, double>> probability_range(const ScoreMap& map) {
  if (map.probability.empty()) return std::nullopt;
  const cv::Mat candidates = map.probability == map.probability;  // NaN != NaN: cells without a candidate
  if (cv::countNonZero(candidates) == 0) return std::nullopt;
  double lo = 0, hi = 0;
  cv::minMaxIdx(map.probability, &lo, &hi, nullptr, nullptr, candidates);
  return std::pair{lo, hi};
}

cv::Mat draw_score_map(const cv::Mat& frame, const ScoreMap& map, const Box& box) {
  cv::Mat out = frame.clone();
  const cv::Rect image(0, 0, out.cols, out.rows);
  const cv::Rect area = cv::Rect(int(std::floor(map.area.x)), int(std::floor(map.area.y)),
                                 int(std::ceil(map.area.w)), int(std::ceil(map.area.h)));
  const cv::Rect visible = area & image;
  if (!map.probability.empty() && map.probability.type() == CV_32F && visible.area() > 0) {
    // One cell per grid entry, nearest-neighbour, over the whole area.
    cv::Mat grid;
    cv::resize(map.probability, grid, area.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat valid = grid == grid;  // NaN != NaN: cells without a candidate
    cv::Mat bytes;
    cv::Mat clipped = cv::max(cv::min(grid, 1.0), 0.0);
    clipped.setTo(0, ~valid);
    clipped.convertTo(bytes, CV_8U, 255.0);
    cv::Mat heat;
    cv::applyColorMap(bytes, heat, cv::COLORMAP_JET);
    const cv::Rect inner = visible - area.tl();
    cv::Mat blended;
    cv::addWeighted(out(visible), 0.45, heat(inner), 0.55, 0, blended);
    blended.copyTo(out(visible), valid(inner));
    cv::rectangle(out, area, cv::Scalar(255, 255, 255), 1);
  }
  cv::rectangle(out, cv::Rect2d(box.x, box.y, box.w, box.h), cv::Scalar(255, 255, 255), 2);
  const auto [lo, hi] = probability_range(map).value_or(std::pair{0.0, 0.0});
  const std::string text = cv::format("%s %dx%d: p %.2f..%.2f (blue 0, red 1)", map.name.c_str(),
                                      map.probability.cols, map.probability.rows, lo, hi);
  cv::putText(out, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(out, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}

void write_score_maps(const std::filesystem::path& dir, std::size_t frame_index, const cv::Mat& frame,
                      const std::vector<ScoreMap>& maps, const Box& box) {
  for (const auto& map : maps) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06zu_", frame_index);
    const auto file = dir / (name + map.name + ".png");
    bool ok = false;
    try {
      ok = cv::imwrite(file.string(), draw_score_map(frame, map, box));
    } catch (const cv::Exception& e) {
      throw Error(file.string() + ": cannot write the score map: " + e.msg);
    }
    if (!ok) throw Error(file.string() + ": cannot write the score map");
  }
}

}  // namespace ilnet
