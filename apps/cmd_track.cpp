// `ilnet track`, `ilnet demo` and `ilnet trackers`.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "ilnet/ilnet.hpp"
#include "ilnet/threads.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;

namespace ilnet::app {

std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::string part;
  auto take = [&] {
    if (part.empty()) throw Error(option + ": empty name in '" + text + "'");
    if (std::find(out.begin(), out.end(), part) != out.end()) throw Error(option + ": '" + part + "' is named twice");
    out.push_back(part);
    part.clear();
  };
  auto trim = [](std::string& t) {
    t.erase(0, t.find_first_not_of(" \t"));
    t.erase(t.find_last_not_of(" \t") + 1);
  };
  for (char c : text) {
    if (c == ',') {
      trim(part);
      take();
    } else {
      part.push_back(c);
    }
  }
  trim(part);
  take();
  return out;
}

void add_threads_option(CLI::App& app, ThreadSetting& setting) {
  app.add_option("--threads", setting.text,
                 "Threads to compute with: auto (up to the CPUs this process may use, fewer while other work "
                 "competes for them) or a fixed number")
      ->capture_default_str();
}

std::optional<unsigned long long> whole_number(const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  try {
    return std::stoull(text, nullptr, 10);
  } catch (const std::exception&) {
    return std::nullopt;  // beyond 64 bits
  }
}

void use_threads(ThreadSetting& s) {
  s.adaptive = s.text == "auto";
  if (s.adaptive) {
    s.threads = available_cpus();
  } else {
    const auto n = whole_number(s.text);
    if (!n || *n < 1 || *n > 999999)
      throw Error("--threads: must be auto or a whole number at least 1 (up to 999999), got '" + s.text + "'");
    s.threads = int(*n);
  }
  cv::setNumThreads(s.threads);  // OpenCV's own pool (CSRT, KCF, image functions); CNN trackers: TrackerOptions
}

void add_models_dir_option(CLI::App& app, std::string& dir) {
  if (const char* env = std::getenv("ILNET_MODELS"); env && *env) dir = env;
  app.add_option("--models-dir", dir,
                 "CNN trackers: folder of the backbones' model files (default: $ILNET_MODELS, else the installed or "
                 "source-tree models/)");
}

void add_param_option(CLI::App& app, std::vector<std::string>& specs) {
  app.add_option("--param", specs,
                 "NAME=VALUE (or TRACKER.NAME=VALUE): a tracker parameter (see `ilnet trackers --params`); repeatable");
}

std::pair<std::string, std::string> split_assignment(const std::string& spec, const std::string& option,
                                                     const std::string& form) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw Error(option + ": expected " + form + ", got '" + spec + "'");
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

std::map<std::string, std::string> parse_params(const std::vector<std::string>& specs) {
  std::map<std::string, std::string> out;
  for (const auto& spec : specs) {
    auto [name, value] = split_assignment(spec, "--param", "NAME=VALUE");
    if (out.count(name)) throw Error("--param: " + name + " is given twice");
    out.emplace(std::move(name), std::move(value));
  }
  return out;
}

namespace {

CLI::Validator integer_at_least(unsigned long long lowest, const std::string& description) {
  return CLI::Validator(
      [lowest, description](std::string& value) -> std::string {
        const auto n = whole_number(value);
        if (!n || *n < lowest) return "'" + value + "' is not " + description;
        return {};
      },
      description);
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> parse_frame_list(const std::string& text, const std::string& option) {
  std::vector<std::pair<std::size_t, std::size_t>> frames;
  if (text.empty()) return frames;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const std::size_t dash = item.find('-');
    const auto first = whole_number(item.substr(0, dash));
    const auto last = dash == std::string::npos ? first : whole_number(item.substr(dash + 1));
    if (!first || !last || *first < 1 || *last < *first)
      throw Error(option + ": expected frames like 2,40-60 (1-based, ranges low-high), got '" + item + "'");
    frames.emplace_back(std::size_t(*first), std::size_t(*last));
    start = comma + 1;
  }
  return frames;
}

CLI::Validator non_negative_integer() { return integer_at_least(0, "a whole number >= 0"); }
CLI::Validator positive_integer() { return integer_at_least(1, "a whole number >= 1"); }

namespace {

struct TrackArgs {
  std::string input;
  int camera = -1;  // -1: no camera
  std::string tracker = default_tracker_name();
  std::string backbone, backbone_model, models_dir;
  std::string init;
  std::string groundtruth;
  std::string out, stats, video_out;
  std::string score_maps, score_map_frames;
  std::string size_profile;
  std::uint64_t seed = 0;
  std::size_t max_frames = 0;
  bool no_progress = false;
  ThreadSetting threads;
  std::vector<std::string> params;
};

void add_common_options(CLI::App& app, TrackArgs& a) {
  app.add_option("--tracker,-t", a.tracker, "Tracker name (see `ilnet trackers`)")->capture_default_str();
  app.add_option("--init", a.init, "Initial box x,y,w,h in box-file coordinates (OTB: 1-based pixels)");
  app.add_option("--backbone", a.backbone, "CNN trackers: backbone (see `ilnet models`; default mobilenetv3)");
  app.add_option("--backbone-model", a.backbone_model, "CNN trackers: the backbone's model file (vggm: imagenet-vgg-m.mat)");
  add_models_dir_option(app, a.models_dir);
  app.add_option("--stats", a.stats, "Per-frame stats and summary as JSON");
  app.add_option("--video-out", a.video_out, "Annotated video (.avi MJPG or .mp4)");
  app.add_option("--score-maps", a.score_maps,
                 "Folder for the tracker's candidate score maps drawn over each frame (ILNET: coarse and fine), "
                 "frame_NNNNNN_<map>.png");
  app.add_option("--score-map-frames", a.score_map_frames,
                 "Frames whose score maps --score-maps writes, e.g. 2,40-60 (default: all)");
  app.add_option("--size-profile", a.size_profile,
                 "CSV of the object head's margins at each frame's ground-truth centre for sizes 1.05^-6..1.05^6 "
                 "times the truth (CNN trackers; needs ground truth)");
  app.add_option("--seed", a.seed, "Seed of every random choice")->capture_default_str()->check(non_negative_integer());
  app.add_option("--max-frames", a.max_frames, "Stop after this many frames (0: all)")->check(non_negative_integer());
  app.add_flag("--no-progress", a.no_progress, "No progress bar");
  add_threads_option(app, a.threads);
  add_param_option(app, a.params);
}

int run_track(const TrackArgs& a, const std::string& default_out) {
  ThreadSetting threads = a.threads;
  use_threads(threads);
  Sequence seq;
  std::unique_ptr<FrameSource> frames;
  std::string input;
  const std::string boxes_out = !a.out.empty() ? a.out : !default_out.empty() ? default_out : std::string(kStdoutName);
  if (!a.score_map_frames.empty() && a.score_maps.empty()) throw Error("--score-map-frames needs --score-maps");
  const auto score_map_frames = parse_frame_list(a.score_map_frames, "--score-map-frames");
  check_output_paths({{"--out", boxes_out}, {"--stats", a.stats}, {"--video-out", a.video_out},
                      {"--score-maps", a.score_maps, true}, {"--size-profile", a.size_profile}},
                     {{"INPUT", a.input}, {"--groundtruth", a.groundtruth}, {"--backbone-model", a.backbone_model}});
  if (!a.video_out.empty()) check_video_output(a.video_out);
  if (a.camera >= 0) {
    if (!a.input.empty()) throw Error("give either an input or --camera, not both");
    frames = open_camera(a.camera);
    input = "camera " + std::to_string(a.camera);
    seq.name = "camera" + std::to_string(a.camera);
  } else {
    if (a.input.empty()) throw Error("no input: give a sequence folder, an image folder, a video file or --camera N");
    seq = load_input(a.input);
    frames = open_frames(seq);
    input = a.input;
  }
  if (!a.groundtruth.empty()) {
    seq.groundtruth_file = a.groundtruth;
    seq.groundtruth = read_box_file(a.groundtruth);
  }
  Box init;
  if (!a.init.empty()) init = parse_box(a.init, "--init");
  else if (!seq.groundtruth.empty()) init = seq.groundtruth.front();
  else throw Error(input + ": no ground truth to start from; give --init x,y,w,h");
  const std::string what = a.init.empty() ? seq.groundtruth_file.string() + ":1" : std::string("--init");
  if (!init.valid()) check_init_box(init, 1, 1, what, BoxShown::kAsInFile);  // throws with the box and where it came from
  if (!a.size_profile.empty()) {
    if (is_standard_output(a.size_profile)) throw Error("--size-profile needs a file name, not standard output");
    if (seq.groundtruth.empty()) throw Error("--size-profile needs ground truth: an OTB sequence or --groundtruth");
  }

  TrackerOptions tracker_options{a.seed, a.backbone, a.backbone_model, threads.threads, threads.adaptive};
  tracker_options.params = parse_params(a.params);
  tracker_options.models_dir = a.models_dir;
  auto tracker = create_tracker(a.tracker, tracker_options);
  if (!a.size_profile.empty() && (!tracker->diagnostics() || !tracker->diagnostics()->has_size_profile()))
    throw Error("--size-profile: " + tracker->name() + " has no object head to profile (ilnet and mdnet have)");
  RunOptions options;
  options.boxes_out = boxes_out;
  options.init_source = what;
  options.score_note = tracker_info(a.tracker).score_note;
  options.stats_out = a.stats;
  options.video_out = a.video_out;
  options.score_map_dir = a.score_maps;
  options.score_map_frames = score_map_frames;
  options.size_profile_out = a.size_profile;
  options.groundtruth = seq.groundtruth;
  options.max_frames = a.max_frames;
  options.seed = a.seed;
  options.input = input;
  ProgressBar bar(tracker->name() + " " + seq.name, !a.no_progress);
  options.progress = [&](std::size_t done, std::optional<std::size_t> total) { bar.update(done, total); };
  options.warn = [&](const std::string& line) { bar.print_line("ilnet: warning: " + line); };
  options.stop = &stop_on_signals();
  RunSummary s;
  try {
    s = run_tracker(*tracker, *frames, init, options);
  } catch (const Error&) {
    bar.finish();
    throw;
  }
  bar.finish();
  const bool boxes_on_stdout = is_standard_output(options.boxes_out);
  std::FILE* report = boxes_on_stdout ? stderr : stdout;
  const std::string fps = s.fps ? cv::format("%.1f fps", *s.fps) : std::string("fps n/a");
  std::fprintf(report, "%s on %s: %zu frames, %s (without the first frame), first frame %.3f s, %zu lost, "
               "%zu re-acquired, peak memory %.0f MB\n", s.tracker.c_str(), seq.name.c_str(), s.frames.size(), fps.c_str(),
               s.first_frame_s, s.lost_frames, s.reacquisitions, s.peak_rss_mb);
  if (!boxes_on_stdout) std::fprintf(report, "boxes: %s\n", options.boxes_out.string().c_str());
  if (!a.stats.empty()) std::fprintf(report, "stats: %s\n", a.stats.c_str());
  if (!a.video_out.empty()) std::fprintf(report, "video: %s\n", a.video_out.c_str());
  if (!tracker->provides_score()) std::fprintf(report, "score: none (%s)\n", options.score_note.c_str());
  if (!s.damaged_frames.empty()) std::fprintf(report, "damaged frames: %zu (listed in the stats)\n", s.damaged_frames.size());
  if (s.interrupted_by) {
    std::fprintf(stderr, "ilnet: interrupted by %s after %zu frames; what was tracked is written\n",
                 s.interrupted_by == SIGINT ? "SIGINT" : s.interrupted_by == SIGTERM ? "SIGTERM" : "a signal",
                 s.frames.size());
    return exit_code_for_signal(s.interrupted_by);
  }
  return 0;
}

}  // namespace

Command add_track_command(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  app.add_option("input", a->input, "OTB sequence folder, folder of images, or video file");
  app.add_option("--camera", a->camera, "Read frames from camera N instead (needs --init)")->check(non_negative_integer());
  app.add_option("--groundtruth", a->groundtruth, "Box file to start from (and draw), for inputs without one");
  app.add_option("--out,-o", a->out, "Boxes in OTB format, one x,y,w,h a frame (default: stdout)");
  add_common_options(app, *a);
  return [a] { return run_track(*a, ""); };
}

// The embedded default job: a pedestrian in vtest.avi from Debian's opencv-doc.
constexpr const char* kDemoVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
constexpr const char* kDemoBox = "639,239,48,84";

Command add_demo_command(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  auto out_dir = std::make_shared<std::string>("demo_out");
  a->input = kDemoVideo;
  a->init = kDemoBox;
  app.add_option("--out-dir", *out_dir, "Folder for boxes, stats and the annotated video")->capture_default_str();
  app.add_option("--video", a->input, "Input video")->capture_default_str();
  add_common_options(app, *a);
  app.get_option("--init")->default_str(kDemoBox);
  return [a, out_dir] {
    const std::string stem = *out_dir + "/" + fs::path(a->input).stem().string() + "_" + a->tracker;
    if (a->stats.empty()) a->stats = stem + ".stats.json";
    if (a->video_out.empty()) a->video_out = stem + ".mp4";
    return run_track(*a, stem + ".txt");
  };
}

Command add_trackers_command(CLI::App& app) {
  auto with_params = std::make_shared<bool>(false);
  app.add_flag("--params", *with_params, "Also list each tracker's parameters (--param NAME=VALUE) and defaults");
  return [with_params] {
    for (const auto& name : tracker_names()) {
      std::string what;
      try {
        auto t = create_tracker(name);
        what = std::string(tracker_info(name).randomised ? "randomised" : "deterministic") +
               (t->provides_score() ? ", gives a confidence score" : ", no confidence score");
      } catch (const Error& e) {
        what = std::string("cannot be built here: ") + e.what();
      }
      std::printf("%-8s %s%s\n", name.c_str(), what.c_str(), name == default_tracker_name() ? " (default)" : "");
      if (*with_params)
        for (const auto& p : tracker_params(name))
          std::printf("    %-28s %-10s %s\n", p.name.c_str(), p.default_value.c_str(), p.help.c_str());
    }
    return 0;
  };
}

}  // namespace ilnet::app
