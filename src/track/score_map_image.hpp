#pragma once
// Score maps drawn over their frame: what `ilnet track --score-maps` writes.
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/tracker.hpp"

namespace ilnet {

// The lowest and highest probability among the map's candidates (cells
// that are not NaN); empty when it has none.
std::optional<std::pair<double, double>> probability_range(const ScoreMap& map);

// The frame with the map's probabilities as a heat overlay on its area (blue
// 0 .. red 1, cells without a candidate left clear), `box` (0-based) drawn
// in white and a legend line.
cv::Mat draw_score_map(const cv::Mat& frame, const ScoreMap& map, const Box& box);

// Writes draw_score_map() of each map as dir/frame_NNNNNN_<name>.png (frame:
// 1-based). Throws ilnet::Error naming the file it cannot write.
void write_score_maps(const std::filesystem::path& dir, std::size_t frame_index, const cv::Mat& frame,
                      const std::vector<ScoreMap>& maps, const Box& box);

}  // namespace ilnet
