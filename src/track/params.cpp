#include "params.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>

#include "ilnet/error.hpp"

namespace ilnet::track {

namespace {

template <class P>
struct Field {
  const char* name;
  const char* help;
  std::function<std::string(const P&)> get;
  std::function<void(P&, const std::string&)> set;  // throws Error with the reason
};

std::string show(int v) { return std::to_string(v); }
std::string show(bool v) { return v ? "true" : "false"; }
std::string show(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Values a parameter may take: whole numbers and reals within [lo, hi].
struct Range {
  double lo = 0, hi = 1e6;
};

void parse(const std::string& text, int& out, Range r) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end || errno == ERANGE || v < r.lo || v > r.hi)
    throw Error("expected a whole number from " + show(r.lo) + " to " + show(r.hi) + ", got '" + text + "'");
  out = int(v);
}
void parse(const std::string& text, double& out, Range r) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end || errno == ERANGE || !std::isfinite(v) || v < r.lo || v > r.hi)
    throw Error("expected a number from " + show(r.lo) + " to " + show(r.hi) + ", got '" + text + "'");
  out = v;
}
// A comma-separated list of reals, each within [lo, hi].
void parse(const std::string& text, std::vector<double>& out, Range r) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    double v = 0;
    parse(text.substr(start, comma - start), v, r);
    values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  out = std::move(values);
}
std::string show(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ",") + show(x);
  return out;
}
void parse(const std::string& text, bool& out, Range) {
  if (text == "true" || text == "1" || text == "on") out = true;
  else if (text == "false" || text == "0" || text == "off") out = false;
  else throw Error("expected true or false, got '" + text + "'");
}

template <class P, class B, class T>
Field<P> field(const char* name, const char* help, T B::*member, Range range = {}) {
  return {name, help, [member](const P& p) { return show(p.*member); },
          [member, range](P& p, const std::string& text) { parse(text, p.*member, range); }};
}

// A number of one of a parameter struct's sample rules' samplers.
template <class P, class B>
Field<P> sampler_field(const char* name, const char* help, SampleRule B::*rule, double SamplerParams::*member,
                       Range range) {
  return {name, help, [rule, member](const P& p) { return show((p.*rule).sampler.*member); },
          [rule, member, range](P& p, const std::string& text) { parse(text, (p.*rule).sampler.*member, range); }};
}

template <class P>
void online_fields(std::vector<Field<P>>& f) {
  f.push_back(field<P>("update_iterations", "SGD iterations of an online update", &OnlineParams::update_iterations));
  f.push_back({"bf16_training", "the heads' SGD steps run their first layer in bfloat16 where the CPU has it",
               [](const P& p) { return show(p.learner.bf16_training); },
               [](P& p, const std::string& text) { parse(text, p.learner.bf16_training, {}); }});
  f.push_back(field<P>("long_term_interval", "frames between long-term updates", &OnlineParams::long_term_interval, {1, 1e6}));
  f.push_back(field<P>("long_term_frames", "frames whose positives the long-term memory keeps",
                       &OnlineParams::long_term_frames, {1, 1e6}));
  f.push_back(field<P>("short_term_frames", "frames whose negatives are kept", &OnlineParams::short_term_frames, {1, 1e6}));
  f.push_back(field<P>("success_threshold", "object probability above which a frame counts as located",
                       &OnlineParams::success_threshold, {0, 1}));
  f.push_back(field<P>("keep_first_frame", "the first frame's positives stay in the memory for good",
                       &OnlineParams::keep_first_frame));
  f.push_back(field<P>("first_frame_positives_kept", "first-frame positives in the memory",
                       &OnlineParams::first_frame_positives_kept));
  f.push_back(field<P>("first_frame_negatives_kept", "first-frame negatives in the memory",
                       &OnlineParams::first_frame_negatives_kept));
  f.push_back(field<P>("box_regression", "bounding-box regression of the reported box", &OnlineParams::box_regression));
  f.push_back(field<P>("box_regression_alpha", "its ridge penalty (relative)", &OnlineParams::box_regression_alpha,
                       {1e-6, 1e6}));
  f.push_back(field<P>("box_regression_samples", "its first-frame samples", &OnlineParams::box_regression_samples,
                       {8, 10000}));
  f.push_back(field<P>("box_regression_max_shift", "its largest move, fraction of the size",
                       &OnlineParams::box_regression_max_shift, {0, 1}));
  f.push_back(field<P>("box_regression_max_scale", "its largest resize factor", &OnlineParams::box_regression_max_scale,
                       {1, 2}));
  f.push_back(sampler_field<P>("box_regression_aspect",
                               "its training boxes' width and height each vary by this factor (1: aspect kept)",
                               &OnlineParams::box_regression_rule, &SamplerParams::aspect, {1, 2}));
  f.push_back(sampler_field<P>("box_regression_scale",
                               "its training boxes' sizes vary by 1.05^(this x U(-1, 1)) (py-MDNet's 1.5^U: 8.3), "
                               "within the first frame's maps",
                               &OnlineParams::box_regression_rule, &SamplerParams::scale, {0, 20}));
  f.push_back({"scale_filter",
               "DSST's scale filter sizes the box: off, reported (the reported box only) or tracked (the tracker's "
               "own box too)",
               [](const P& p) {
                 const char* names[] = {"off", "reported", "tracked"};
                 return std::string(names[int(p.scale_filter)]);
               },
               [](P& p, const std::string& text) {
                 if (text == "off") p.scale_filter = ScaleFilterUse::kOff;
                 else if (text == "reported") p.scale_filter = ScaleFilterUse::kReported;
                 else if (text == "tracked") p.scale_filter = ScaleFilterUse::kTracked;
                 else throw Error("expected off, reported or tracked, got '" + text + "'");
               }});
  f.push_back(field<P>("scale_filter_rate", "the scale filter's learning rate (DSST's 0.025)",
                       &OnlineParams::scale_filter_rate, {0, 1}));
  f.push_back(field<P>("scale_filter_aspect", "a second scale filter over the box's aspect, which the box then takes",
                       &OnlineParams::scale_filter_aspect));
  f.push_back(field<P>("scale_filter_sub_level",
                       "the scale filter's size placed between its levels by a parabola through the peak",
                       &OnlineParams::scale_filter_sub_level));
  f.push_back(sampler_field<P>("positive_scale", "positives' sizes vary by 1.05^(this x clip(N(0, 0.5), -1, 1))",
                               &OnlineParams::positives, &SamplerParams::scale, {0, 20}));
}

const std::vector<Field<IlnetParams>>& ilnet_fields() {
  static const auto fields = [] {
    using P = IlnetParams;
    std::vector<Field<P>> f;
    online_fields(f);
    f.push_back(field<P>("init_iterations", "first-frame SGD iterations", &P::init_iterations));
    f.push_back(field<P>("init_positives", "first-frame positives", &P::init_positives));
    f.push_back(field<P>("init_positives_like_search",
                         "half the first-frame positives from the search map at scale 1, as later frames read "
                         "candidates",
                         &P::init_positives_like_search));
    f.push_back(field<P>("init_localisation_like_search", "the same for the first-frame localisation samples",
                         &P::init_localisation_like_search));
    f.push_back(field<P>("init_localisation_per_class", "first-frame localisation positives of each of the 5 classes",
                         &P::init_localisation_per_class, {1, 1e6}));
    f.push_back(field<P>("init_close_negatives", "first-frame negatives from the search map", &P::init_close_negatives));
    f.push_back(field<P>("init_far_negatives", "first-frame negatives forwarded as patches", &P::init_far_negatives));
    f.push_back(field<P>("map_input", "first-frame and fine-step maps' input size in pixels (139: the paper's)",
                         &P::map_input, {107, 299}));
    f.push_back(field<P>("init_phases",
                         "first-frame maps forwarded this many times (1: once, the paper's), the next three shifted by "
                         "half a cell, the last four by quarter-cell diagonals",
                         &P::init_phases, {1, 8}));
    f.push_back({"init_scales",
                 "first-frame maps' scales, comma-separated, some below 1 and some above (samples of other sizes "
                 "lie between the smallest and the largest)",
                 [](const P& p) { return show(p.init_scales); },
                 [](P& p, const std::string& text) {
                   std::vector<double> scales;
                   parse(text, scales, {0.3, 3});
                   const auto [lo, hi] = std::minmax_element(scales.begin(), scales.end());
                   if (scales.size() > 8) throw Error("expected at most 8 scales (one map each), got '" + text + "'");
                   if (!(*lo < 1 && *hi > 1))
                     throw Error("expected scales below and above 1 (the target's own size between them), got '" +
                                 text + "'");
                   p.init_scales = std::move(scales);
                 }});
    f.push_back(sampler_field<P>("scaled_negative_scale",
                                 "the first frame's scaled close negatives' sizes vary by 1.05^(this x U(-1, 1))",
                                 &P::scaled_close_negatives, &SamplerParams::scale, {0, 30}));
    f.push_back(field<P>("init_blur_copies",
                         "first-frame maps forwarded this many times more from the frame blurred around the target",
                         &P::init_blur_copies, {0, 4}));
    f.push_back(field<P>("init_blur_sigma", "that blur's Gaussian sigma in network pixels (the target spans 75)",
                         &P::init_blur_sigma, {0.1, 20}));
    f.push_back(field<P>("init_context_copies",
                         "first-frame maps forwarded this many times more from frames whose surroundings of the "
                         "target are another part of the frame",
                         &P::init_context_copies, {0, 4}));
    f.push_back(field<P>("init_context_margin", "the part kept around the target there, fraction of its size a side",
                         &P::init_context_margin, {0, 2}));
    f.push_back(field<P>("init_rotation_copies",
                         "first-frame maps forwarded this many times more from the frame turned about the target by "
                         "+d, -d, +2d, -2d degrees",
                         &P::init_rotation_copies, {0, 4}));
    f.push_back(field<P>("init_rotation_degrees", "that turn d, degrees", &P::init_rotation_degrees, {0.5, 22.5}));
    f.push_back(field<P>("init_mirror_copies", "and this many (0 or 1) from the frame mirrored about the target",
                         &P::init_mirror_copies, {0, 1}));
    f.push_back(field<P>("context_negatives", "first-frame negatives from a larger map around the target",
                         &P::context_negatives));
    f.push_back(field<P>("context_input", "that map's input size", &P::context_input, {299, 1536}));
    f.push_back(field<P>("localisation_shift", "fraction of the size a localisation class moves a patch",
                         &P::localisation_shift, {0, 1}));
    f.push_back(field<P>("grid_radius", "coarse grid radius in cells (6: 13 x 13)", &P::grid_radius, {0, 20}));
    f.push_back(field<P>("coarse_top", "object candidates voting for the coarse location (0: all)", &P::coarse_top));
    f.push_back(field<P>("coarse_fallback", "tracking, a frame without coarse object candidates runs the fine step "
                                            "around this many best ones (at most coarse_top) and is lost only if it "
                                            "finds none (0: off)",
                         &P::coarse_fallback, {0, 1000}));
    f.push_back(field<P>("fine_scale", "scale step of the fine maps and samples", &P::fine_scale, {1, 2}));
    f.push_back(field<P>("fine_grid", "fine samples per side", &P::fine_grid, {1, 100}));
    f.push_back(field<P>("fine_extent", "fine displacements span +- this many cells", &P::fine_extent, {0, 3}));
    f.push_back(field<P>("fine_top", "fine samples averaged into the box", &P::fine_top, {1, 10000}));
    f.push_back(field<P>("regression_like_search", "the regressor learns scale 1 from the search map, as applied",
                         &P::regression_like_search));
    f.push_back(field<P>("fine_maps_alike", "the fine step scores on 139 px maps alone, one at scale 1 too",
                         &P::fine_maps_alike));
    f.push_back(field<P>("fine_aspect", "fine samples' aspect varies by up to this factor (1: the box keeps its aspect)",
                         &P::fine_aspect, {1, 2}));
    f.push_back(field<P>("update_positives", "positives collected a frame", &P::update_positives));
    f.push_back(field<P>("update_localisation", "localisation positives collected a frame (a fifth of each class)",
                         &P::update_localisation, {5, 1e6}));
    f.push_back(field<P>("update_negatives", "negatives collected a frame", &P::update_negatives));
    f.push_back(field<P>("distractor_negatives", "coarse candidates scored as the object but away from the box "
                                                 "become negatives", &P::distractor_negatives));
    f.push_back(field<P>("max_search_input", "largest search input while the target is lost", &P::max_search_input, {299, 2048}));
    f.push_back(field<P>("search_widen_step", "search input pixels added per lost frame", &P::search_widen_step,
                         {1, 2048}));
    f.push_back(field<P>("redetection", "lost, scan the whole frame and re-acquire only on confirmed confident "
                                        "detections", &P::redetection));
    f.push_back(field<P>("reacquire_frames", "confident detections in a row that end a loss", &P::reacquire_frames,
                         {1, 100}));
    f.push_back(field<P>("reacquire_gap", "frames without a confident detection allowed between those that end a "
                                          "loss (0: in a row)", &P::reacquire_gap, {0, 100}));
    f.push_back(field<P>("reacquire_near", "with redetection, a confident detection within this many widths (and "
                                           "heights) of the last box before a loss ends it at once (0: off)",
                         &P::reacquire_near, {0, 100}));
    f.push_back(field<P>("max_update_jump",
                         "no samples stored after the centre moved more than this many widths or heights from the "
                         "last (trusted) box (0: any jump)",
                         &P::max_update_jump, {0, 100}));
    f.push_back(field<P>("jump_hold",
                         "after a jump, at most this many located frames store no samples unless back near the "
                         "last trusted box (0: only the jump's own frame)",
                         &P::jump_hold, {0, 100000}));
    f.push_back(field<P>("trusted_search",
                         "while held after a re-detection away from the last trusted box, that box's place is "
                         "searched too, the better candidates win", &P::trusted_search));
    f.push_back(field<P>("trusted_place_first", "held after a re-detection, an object at the last trusted box wins "
                                                "even when it scores lower", &P::trusted_place_first));
    f.push_back(field<P>("forward_candidates", "ablation: coarse candidates forwarded as patches (MDNet_N's way)",
                         &P::forward_candidates));
    f.push_back(field<P>("forward_fine_candidates", "ablation: the fine step's samples forwarded as patches",
                         &P::forward_fine_candidates));
    f.push_back(field<P>("forward_samples", "ablation: training samples forwarded as patches", &P::forward_samples));
    f.push_back(field<P>("gaussian_candidates", "ablation: this many Gaussian candidates instead of the grid (0: grid)",
                         &P::gaussian_candidates, {0, 1e5}));
    f.push_back(field<P>("gaussian_candidate_trans", "their spread, fraction of the mean size",
                         &P::gaussian_candidate_trans, {0, 3}));
    f.push_back(field<P>("localisation_move", "the localisation head moves the coarse candidates",
                         &P::localisation_move));
    f.push_back(field<P>("fine_step", "the fine step (off: the coarse location)", &P::fine_step));
    f.push_back(field<P>("confidence_slope", "reported confidence: sigmoid(slope * margin + offset)",
                         &P::confidence_slope, {1e-6, 100}));
    f.push_back(field<P>("confidence_offset", "its offset", &P::confidence_offset, {-100, 100}));
    return f;
  }();
  return fields;
}

const std::vector<Field<MdnetParams>>& mdnet_fields() {
  static const auto fields = [] {
    using P = MdnetParams;
    std::vector<Field<P>> f;
    online_fields(f);
    f.push_back(field<P>("init_iterations", "first-frame SGD iterations", &P::init_iterations));
    f.push_back(field<P>("init_positives", "first-frame positives", &P::init_positives));
    f.push_back(field<P>("init_negatives", "first-frame negatives", &P::init_negatives));
    f.push_back(field<P>("candidates", "candidates a frame", &P::candidates, {1, 1e5}));
    f.push_back(field<P>("candidate_trans", "candidates' spread, fraction of the mean size", &P::candidate_trans, {0, 3}));
    f.push_back(field<P>("top", "best candidates averaged into the box", &P::top, {1, 1e5}));
    f.push_back(field<P>("update_positives", "positives collected a frame", &P::update_positives));
    f.push_back(field<P>("update_negatives", "negatives collected a frame", &P::update_negatives));
    return f;
  }();
  return fields;
}

template <class P>
std::vector<ParamInfo> describe(const std::vector<Field<P>>& fields, const P& p) {
  std::vector<ParamInfo> out;
  for (const auto& f : fields) out.push_back({f.name, f.get(p), f.help});
  return out;
}

template <class P>
void set(const std::vector<Field<P>>& fields, P& p, const std::map<std::string, std::string>& values) {
  for (const auto& [name, value] : values) {
    const Field<P>* found = nullptr;
    std::string known;
    for (const auto& f : fields) {
      if (name == f.name) found = &f;
      known += (known.empty() ? "" : ", ") + std::string(f.name);
    }
    if (!found) throw Error("unknown parameter '" + name + "' (known: " + known + ")");
    try {
      found->set(p, value);
    } catch (const Error& e) {
      throw Error("parameter " + name + ": " + e.what());
    }
  }
}

// Every parameter by name through its own range check, on a copy.
template <class P>
void check(const std::vector<Field<P>>& fields, const P& p) {
  std::map<std::string, std::string> values;
  for (const auto& f : fields) values[f.name] = f.get(p);
  P copy = p;
  set(fields, copy, values);
}

}  // namespace

std::vector<ParamInfo> describe_params(const IlnetParams& p) { return describe(ilnet_fields(), p); }
std::vector<ParamInfo> describe_params(const MdnetParams& p) { return describe(mdnet_fields(), p); }
void set_params(IlnetParams& p, const std::map<std::string, std::string>& v) { set(ilnet_fields(), p, v); }
void set_params(MdnetParams& p, const std::map<std::string, std::string>& v) { set(mdnet_fields(), p, v); }
void check_params(const IlnetParams& p) { check(ilnet_fields(), p); }
void check_params(const MdnetParams& p) { check(mdnet_fields(), p); }

}  // namespace ilnet::track
