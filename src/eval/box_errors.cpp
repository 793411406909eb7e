#include "ilnet/box_errors.hpp"

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>

#include "ilnet/report.hpp"

namespace ilnet {

namespace {

// The columns of a table row: the AUCs, then the biases.
std::vector<double> columns(const BoxErrors& e) {
  return {e.auc, e.auc_true_size, e.auc_true_centre, e.centre_dx, e.centre_dy, e.log_width, e.log_height,
          e.aspect_error};
}

std::string row(const std::string& name, const std::string& frames, const std::vector<double>& v) {
  std::string out = "| " + name + " | " + frames;
  for (double x : v) out += cv::format(" | %.3f", x);
  return out + " |\n";
}

}  // namespace

BoxErrors box_errors(const std::vector<Box>& groundtruth, const std::vector<Box>& result, const ScoringRules& rules) {
  std::vector<Box> true_size = result, true_centre = result;
  for (std::size_t i = 0; i < result.size() && i < groundtruth.size(); ++i) {
    const Box &b = result[i], &t = groundtruth[i];
    if (!b.valid() || !t.valid()) continue;
    true_size[i] = box_at_centre(b.center_x(), b.center_y(), t.w, t.h);
    true_centre[i] = box_at_centre(t.center_x(), t.center_y(), b.w, b.h);
  }
  BoxErrors e;
  const SequenceScore score = score_sequence(groundtruth, result, rules);
  e.auc = score.curves.auc();
  e.auc_true_size = score_sequence(groundtruth, true_size, rules).curves.auc();
  e.auc_true_centre = score_sequence(groundtruth, true_centre, rules).curves.auc();
  for (std::size_t i = 0; i < result.size() && i < score.overlap.size(); ++i) {
    const Box &b = result[i], &t = groundtruth[i];
    if (!(score.overlap[i] > 0) || !b.valid() || !t.valid()) continue;
    e.centre_dx += (b.center_x() - t.center_x()) / t.w;
    e.centre_dy += (b.center_y() - t.center_y()) / t.h;
    const double log_w = std::log(b.w) - std::log(t.w), log_h = std::log(b.h) - std::log(t.h);
    e.log_width += log_w;
    e.log_height += log_h;
    e.aspect_error += std::abs(log_w - log_h);
    ++e.frames_on_target;
  }
  if (const double n = double(e.frames_on_target); n > 0)
    for (double* v : {&e.centre_dx, &e.centre_dy, &e.log_width, &e.log_height, &e.aspect_error}) *v /= n;
  return e;
}

std::string box_errors_markdown(const std::vector<std::pair<std::string, std::filesystem::path>>& results,
                                const std::vector<Annotation>& annotations, bool strict,
                                std::vector<std::string>& warnings) {
  std::ostringstream out;
  out << "## Box errors\n\nAUC with the boxes as they are, with each box given the ground truth's size (centre "
         "kept), and centred on the ground truth's centre (size kept); then, over the frames on the target "
         "(overlap > 0), the mean centre offset in the truth's widths (dx) and heights (dy), the mean log size "
         "ratios (box / truth) and the mean |log aspect ratio| error.\n";
  for (const auto& [name, dir] : results) {
    const auto boxes = read_result_files(dir, annotations, strict, warnings);
    out << "\n### " << name << "\n\n| sequence | frames on target | AUC | AUC, truth's size | AUC, truth's centre "
        << "| dx | dy | log w | log h | aspect error |\n|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> mean(8, 0.0), mean_abs(8, 0.0);
    std::size_t sequences = 0;
    for (const auto& a : annotations) {
      const auto it = boxes.find(a.name);
      if (it == boxes.end()) continue;
      const BoxErrors e = box_errors(a.groundtruth, it->second, scoring_rules(a));
      const auto v = columns(e);
      out << row(a.name, std::to_string(e.frames_on_target), v);
      for (std::size_t k = 0; k < v.size(); ++k) mean[k] += v[k], mean_abs[k] += std::abs(v[k]);
      ++sequences;
    }
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] /= double(sequences), mean_abs[k] /= double(sequences);
    const std::string over = std::to_string(sequences) + " sequences";
    out << row("mean", over, mean) << row("mean of absolute values", over, mean_abs);
  }
  return out.str();
}

}  // namespace ilnet
