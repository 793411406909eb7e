// The scale filter alone (src/track/scale_filter.hpp): over a dataset, each
// sequence's filter is given the ground truth's centre every frame and learns
// on every frame with a valid truth, so that its size error is measured apart
// from the tracker's centre errors and losses. Prints a Markdown table of the
// mean |log(filter size / truth size)| per sequence (size: sqrt(area)),
// beside the first box's size kept throughout.
//
//   ilnet_scale_filter_bench DATASET [--model-area N] [--rate R] [--step S]
//                            [--scales N] [--sub-level 0|1] [--shift D]
//                            [--sequences A,B]
//
// --shift D moves every centre given by D pixels right and down: how much
// the filter's path hangs on its centre's last pixel.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "track/scale_filter.hpp"

using namespace ilnet;

namespace {

struct SizeErrors {
  double mean_abs = 0, mean_signed = 0, worst = 0, kept_first = 0;
  int frames = 0;
};

double log_size_ratio(double w, double h, const Box& truth) { return 0.5 * std::log(w * h / truth.area()); }

SizeErrors run_sequence(const Sequence& seq, const track::ScaleFilterParams& params, double shift) {
  SizeErrors e;
  auto frames = open_frames(seq);
  track::ScaleFilter filter(params);
  cv::Mat frame;
  Box first, last;
  for (std::size_t i = 0; frames->next(frame) && i < seq.groundtruth.size(); ++i) {
    const Box& truth = seq.groundtruth[i];
    const bool valid = truth.valid() && !(i < seq.absent.size() && seq.absent[i]);
    if (i == 0) {
      if (!valid) throw Error(seq.name + ": the first frame has no valid ground truth");
      try {
        filter.init(frame, truth);
      } catch (const Error& e) {
        throw Error(seq.name + ": " + e.what());
      }
      first = last = truth;
      continue;
    }
    if (valid) last = truth;
    const cv::Size2d size = filter.track(frame, {last.center_x() + shift, last.center_y() + shift}, valid);
    if (!valid) continue;
    const double err = log_size_ratio(size.width, size.height, truth);
    e.mean_abs += std::abs(err), e.mean_signed += err, e.worst = std::max(e.worst, std::abs(err));
    e.kept_first += std::abs(log_size_ratio(first.w, first.h, truth));
    ++e.frames;
  }
  if (e.frames > 0) e.mean_abs /= e.frames, e.mean_signed /= e.frames, e.kept_first /= e.frames;
  return e;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"The scale filter alone, given the truth's centres: its size error per sequence"};
  track::ScaleFilterParams params;
  std::string dataset;
  std::vector<std::string> only;
  double shift = 0;
  app.add_option("DATASET", dataset, "A dataset folder (any layout the library reads)")->required();
  app.add_option("--model-area", params.max_model_area, "Pixels of the patch each level is sampled to")
      ->check(CLI::Range(16, 1 << 20));
  app.add_option("--rate", params.learning_rate, "The filter's learning rate")->check(CLI::Range(0.0, 1.0));
  app.add_option("--step", params.step, "One level's size factor");
  app.add_option("--scales", params.scales, "The pyramid's levels (odd)")->check(CLI::Range(3, 255));
  int sub_level = params.sub_level;
  app.add_option("--sub-level", sub_level, "The size placed between levels (0 or 1)")->check(CLI::Range(0, 1));
  app.add_option("--shift", shift, "Pixels every given centre is moved right and down")
      ->check(CLI::Range(-1e6, 1e6));
  app.add_option("--sequences", only, "Only these sequences (comma-separated)")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  params.sub_level = sub_level == 1;
  for (const std::string& name : only)
    if (name.empty()) throw Error("--sequences: an empty name");
  track::ScaleFilter check(params);  // the parameters' errors before the dataset is read
  const std::vector<Sequence> seqs = load_dataset(dataset, only);
  std::printf("Scale filter alone, given the truth's centres (moved by %.2f px): scales %d, step %.3f, rate %.3f, "
              "model area %d, sub-level %s\n\n",
              shift, params.scales, params.step, params.learning_rate, params.max_model_area,
              params.sub_level ? "on" : "off");
  std::printf("| sequence | frames | mean \\|log size error\\| | mean signed | worst | first size kept |\n");
  std::printf("|---|---|---|---|---|---|\n");
  double sum_abs = 0, sum_kept = 0;
  int measured = 0;
  for (const Sequence& seq : seqs) {
    const SizeErrors e = run_sequence(seq, params, shift);
    if (e.frames == 0) {  // no truth after the first frame (a test split): not in the mean
      std::printf("| %s | 0 | - | - | - | - |\n", seq.name.c_str());
      continue;
    }
    std::printf("| %s | %d | %.3f | %+.3f | %.3f | %.3f |\n", seq.name.c_str(), e.frames, e.mean_abs, e.mean_signed,
                e.worst, e.kept_first);
    std::fflush(stdout);
    sum_abs += e.mean_abs, sum_kept += e.kept_first, ++measured;
  }
  if (measured > 0)
    std::printf("| mean | %d sequences | %.4f | | | %.4f |\n", measured, sum_abs / measured, sum_kept / measured);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "ilnet_scale_filter_bench: error: %s\n", e.what());
  return 1;
}
