// `ilnet track`, `ilnet demo` and `ilnet trackers`.
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "ilnet/ilnet.hpp"
#include "ilnet/threads.hpp"
#include "progress.hpp"

namespace ilnet::app {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string part;
  for (char c : text + ",") {
    if (c == ',') {
      if (!part.empty()) out.push_back(part);
      part.clear();
    } else if (c != ' ') {
      part.push_back(c);
    }
  }
  return out;
}

void add_threads_option(CLI::App& app, int& threads) {
  app.add_option("--threads", threads, "Threads to compute with (default: the CPUs this process may use)")
      ->capture_default_str();
}

void use_threads(int threads) {
  if (threads < 1) throw Error("--threads: must be at least 1, got " + std::to_string(threads));
  cv::setNumThreads(threads);  // OpenCV's own pool (CSRT, KCF, image functions); CNN trackers: TrackerOptions
}

namespace {

struct TrackArgs {
  std::string input;
  int camera = -1;
  std::string tracker = default_tracker_name();
  std::string backbone, backbone_model;
  std::string init;
  std::string groundtruth;
  std::string out, stats, video_out;
  std::uint64_t seed = 0;
  std::size_t max_frames = 0;
  bool no_progress = false;
  int threads = available_cpus();
};

void add_common_options(CLI::App& app, TrackArgs& a) {
  app.add_option("--tracker,-t", a.tracker, "Tracker name (see `ilnet trackers`)")->capture_default_str();
  app.add_option("--init", a.init, "Initial box x,y,w,h in box-file coordinates (OTB: 1-based pixels)");
  app.add_option("--backbone", a.backbone, "CNN trackers: backbone (see `ilnet models`; default mobilenetv3)");
  app.add_option("--backbone-model", a.backbone_model, "CNN trackers: the backbone's model file (vggm: imagenet-vgg-m.mat)");
  app.add_option("--stats", a.stats, "Per-frame stats and summary as JSON");
  app.add_option("--video-out", a.video_out, "Annotated video (.avi MJPG or .mp4)");
  app.add_option("--seed", a.seed, "Seed of every random choice")->capture_default_str();
  app.add_option("--max-frames", a.max_frames, "Stop after this many frames (0: all)");
  app.add_flag("--no-progress", a.no_progress, "No progress bar");
  add_threads_option(app, a.threads);
}

int run_track(const TrackArgs& a, const std::string& default_out) {
  use_threads(a.threads);
  Sequence seq;
  std::unique_ptr<FrameSource> frames;
  std::string input;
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
  if (!init.valid()) check_init_box(init, 1, 1, what);  // throws with the box and where it came from

  auto tracker = create_tracker(a.tracker, TrackerOptions{a.seed, a.backbone, a.backbone_model, a.threads});
  RunOptions options;
  options.boxes_out = !a.out.empty() ? a.out : !default_out.empty() ? default_out : std::string("/dev/stdout");
  options.init_source = what;
  options.stats_out = a.stats;
  options.video_out = a.video_out;
  options.groundtruth = seq.groundtruth;
  options.max_frames = a.max_frames;
  options.seed = a.seed;
  options.input = input;
  ProgressBar bar(tracker->name() + " " + seq.name, !a.no_progress);
  options.progress = [&](std::size_t done, std::optional<std::size_t> total) { bar.update(done, total); };
  RunSummary s;
  try {
    s = run_tracker(*tracker, *frames, init, options);
  } catch (const Error&) {
    bar.finish();
    throw;
  }
  bar.finish();
  const bool boxes_on_stdout = options.boxes_out == "/dev/stdout";
  std::FILE* report = boxes_on_stdout ? stderr : stdout;
  std::fprintf(report, "%s on %s: %zu frames, %.1f fps (without the first frame), first frame %.3f s, %zu lost, "
               "peak memory %.0f MB\n", s.tracker.c_str(), seq.name.c_str(), s.frames.size(), s.fps, s.first_frame_s,
               s.lost_frames, s.peak_rss_mb);
  if (!boxes_on_stdout) std::fprintf(report, "boxes: %s\n", options.boxes_out.string().c_str());
  if (!a.stats.empty()) std::fprintf(report, "stats: %s\n", a.stats.c_str());
  if (!a.video_out.empty()) std::fprintf(report, "video: %s\n", a.video_out.c_str());
  if (!tracker->provides_score()) std::fprintf(report, "score: none (%s)\n", tracker->score_note().c_str());
  return 0;
}

}  // namespace

Command add_track_command(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  app.add_option("input", a->input, "OTB sequence folder, folder of images, or video file");
  app.add_option("--camera", a->camera, "Read frames from camera N instead (needs --init)");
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
    const std::string stem = *out_dir + "/vtest_" + a->tracker;
    if (a->stats.empty()) a->stats = stem + ".stats.json";
    if (a->video_out.empty()) a->video_out = stem + ".mp4";
    return run_track(*a, stem + ".txt");
  };
}

Command add_trackers_command(CLI::App&) {
  return [] {
    for (const auto& name : tracker_names()) {
      std::string what;
      try {
        auto t = create_tracker(name);
        what = std::string(t->randomised() ? "randomised" : "deterministic") +
               (t->provides_score() ? ", gives a confidence score" : ", no confidence score");
      } catch (const Error& e) {
        what = std::string("cannot be built here: ") + e.what();
      }
      std::printf("%-8s %s%s\n", name.c_str(), what.c_str(), name == default_tracker_name() ? " (default)" : "");
    }
    return 0;
  };
}

}  // namespace ilnet::app
