#pragma once
// Where a tracker's success AUC goes (`ilnet score --box-errors`): what its
// boxes' size and their centres each cost, and their biases while on the
// target. Size and centre oracles: the AUC again with each box given the
// ground truth's size (its centre kept), or moved onto the ground truth's
// centre (its size kept).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ilnet/box.hpp"
#include "ilnet/data.hpp"
#include "ilnet/otb_eval.hpp"

namespace ilnet {

struct BoxErrors {
  double auc = 0;              // the boxes as they are
  double auc_true_size = 0;    // each box with the ground truth's width and height, centred where it was
  double auc_true_centre = 0;  // each box centred on the ground truth's centre, its own size kept
  // Means over the frames on the target (overlap > 0), 0 without any:
  // the centre offset (box - truth) in the truth's widths / heights, the log
  // size ratio log(box / truth) across and down, and |log(box aspect /
  // truth aspect)|.
  double centre_dx = 0, centre_dy = 0, log_width = 0, log_height = 0, aspect_error = 0;
  std::size_t frames_on_target = 0;
};

// Requires what score_sequence() requires. A frame whose box or ground
// truth lacks a positive finite size keeps its box in both oracles (and is
// scored as score_sequence() scores it).
BoxErrors box_errors(const std::vector<Box>& groundtruth, const std::vector<Box>& result,
                     const ScoringRules& rules = {});

// Markdown: for each named result folder (read and checked as
// score_result_files() reads them: the same errors and warnings), a table of
// box_errors() per sequence, then their mean and the mean of their absolute
// values over the sequences.
std::string box_errors_markdown(const std::vector<std::pair<std::string, std::filesystem::path>>& results,
                                const std::vector<Annotation>& annotations, bool strict,
                                std::vector<std::string>& warnings);

}  // namespace ilnet
