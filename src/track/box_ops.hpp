#pragma once
// Box operations the CNN trackers share.
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"

namespace ilnet::track {

// MDNet keeps boxes at least 10 px and their centres inside the image.
Box clamp_box(Box b, cv::Size image);

// ILNET's candidates stay inside the image up to a tenth of their size, and
// its boxes wholly (py-MDNet's `valid` sampling): a patch mostly off the
// frame is grey padding, which the object head can score high, and the
// tracker would park in a corner, sure of itself.
bool inside_image(const Box& b, cv::Size image);
Box keep_inside(Box b, cv::Size image);

// How far `to`'s centre lies from `from`'s, in `from`'s widths across or
// heights down, whichever is more (ILNET's drift control and re-detection).
double jump_in_sizes(const Box& from, const Box& to);

// The logistic of a logit margin: the two-class softmax probability.
double probability_of(double margin);

// The mean of the k highest-scoring boxes and their mean logit margin (MDNet /
// ILNET's final box; probability_of(margin) is their confidence).
std::pair<Box, double> mean_of_best(const std::vector<Box>& boxes, const std::vector<float>& margin, std::size_t k);

}  // namespace ilnet::track
