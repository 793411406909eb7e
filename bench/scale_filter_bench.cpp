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
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

double number(const std::string& option, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) throw Error(option + ": not a number: " + text);
  return v;
}

int whole_number(const std::string& option, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi)
    throw Error(option + ": needs a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ": " +
                text);
  return int(v);
}

const char* const kUsage =
    "usage: %s DATASET [--model-area N] [--rate R] [--step S] [--scales N] [--sub-level 0|1] [--shift D] "
    "[--sequences A,B]\n";

}  // namespace

int main(int argc, char** argv) try {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf(kUsage, argv[0]);
      return 0;
    }
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, kUsage, argv[0]);
    return 2;
  }
  track::ScaleFilterParams params;
  std::vector<std::string> only;
  double shift = 0;
  for (int i = 2; i < argc; i += 2) {
    const std::string option = argv[i];
    if (i + 1 >= argc) throw Error(option + ": needs a value");
    const char* value = argv[i + 1];
    if (option == "--model-area") params.max_model_area = whole_number(option, value, 16, 1 << 20);
    else if (option == "--rate") params.learning_rate = number(option, value);
    else if (option == "--step") params.step = number(option, value);
    else if (option == "--scales") params.scales = whole_number(option, value, 3, 255);
    else if (option == "--sub-level") params.sub_level = whole_number(option, value, 0, 1) == 1;
    else if (option == "--shift") shift = number(option, value);
    else if (option == "--sequences") {
      const std::string list = value;
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        if (comma == at) throw Error("--sequences: an empty name in \"" + list + "\"");
        only.push_back(list.substr(at, comma - at));
        at = comma + 1;
      }
    } else throw Error("unknown option " + option);
  }
  track::ScaleFilter check(params);  // the parameters' errors before the dataset is read
  const std::vector<Sequence> seqs = load_dataset(argv[1], only);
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
