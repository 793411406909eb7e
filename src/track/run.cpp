// The tracking loop: frames in, boxes / stats / annotated video out.
#include "ilnet/run.hpp"

#include <filesystem>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <csignal>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ilnet/error.hpp"
#include "data/video_file.hpp"
#include "score_map_image.hpp"

namespace fs = std::filesystem;

namespace ilnet {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

cv::Rect2d to_rect(const Box& b) { return {b.x, b.y, b.w, b.h}; }

void annotate(cv::Mat& frame, std::size_t index, const FrameStat& stat, const Box& box, const Box* gt,
              double fps, const std::string& tracker) {
  if (gt && gt->valid()) cv::rectangle(frame, to_rect(*gt), cv::Scalar(0, 200, 0), 2);
  const cv::Scalar color = stat.located ? cv::Scalar(0, 220, 255) : cv::Scalar(0, 0, 255);
  cv::rectangle(frame, to_rect(box), color, 2);
  char text[160];
  const std::string score = stat.score ? cv::format("%.2f", *stat.score) : std::string("n/a");
  std::snprintf(text, sizeof text, "%s  #%zu  score %s  %.1f fps%s", tracker.c_str(), index, score.c_str(), fps,
                stat.located ? "" : "  LOST");
  cv::putText(frame, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(frame, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int video_fourcc(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".avi") return cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  if (ext == ".mp4") return cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  return 0;
}

// The annotated video, written to a temporary file beside the target and
// renamed over it once it is read back whole: OpenCV's writer reports no
// write errors (a full disk gives a cut file and no word), and a reader of
// the target never sees a half-written video.
class VideoOutput {
 public:
  explicit VideoOutput(fs::path file) : file_(std::move(file)) {}
  ~VideoOutput() {
    writer_.release();
    if (!temp_.empty()) ::unlink(temp_.c_str());
  }

  void write(const cv::Mat& frame, double fps) {
    if (!writer_.isOpened()) open(frame.size(), fps);
    writer_.write(frame);
    ++frames_;
  }

  // Finalises the video and moves it into place. Throws ilnet::Error naming
  // the file if it cannot be read back with every frame written.
  void close() {
    if (!writer_.isOpened()) return;
    writer_.release();
    if (temp_.empty()) return;
    cv::VideoCapture back = open_video_file(temp_);
    std::size_t readable = 0;
    while (back.isOpened() && back.grab()) ++readable;
    back.release();
    if (readable < frames_) {
      ::unlink(temp_.c_str());
      temp_.clear();
      fail(file_, "video was not written completely (" + std::to_string(frames_) + " frames written, " +
                      std::to_string(readable) + " readable): disk full or write error?");
    }
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
      const int err = errno;
      ::unlink(temp_.c_str());
      temp_.clear();
      fail(file_, std::string("cannot be written: ") + std::strerror(err));
    }
    temp_.clear();
  }

 private:
  void open(cv::Size size, double fps) {
    ensure_parent_folder(file_);
    target_ = fs::weakly_canonical(fs::absolute(file_));  // a symlink's target is replaced, the link kept
    std::error_code ec;
    fs::path path = target_;
    if (!fs::exists(target_, ec) || fs::is_regular_file(target_, ec)) {
      std::string name = (target_.parent_path() / (".ilnet-XXXXXX" + file_.extension().string())).string();
      const int fd = ::mkstemps(name.data(), int(file_.extension().string().size()));
      if (fd < 0) fail(file_, std::string("cannot be written: ") + std::strerror(errno));
      ::close(fd);
      temp_ = path = name;
    }
    writer_.open(path.string(), cv::CAP_FFMPEG, video_fourcc(file_), fps > 0 ? fps : 25.0, size);
    if (!writer_.isOpened()) fail(file_, "cannot be written as a video");
  }

  fs::path file_, target_, temp_;
  cv::VideoWriter writer_;
  std::size_t frames_ = 0;
};

std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

// Each score map's highest probability; a map without any candidate is
// left out.
std::vector<std::pair<std::string, double>> best_candidates(const std::vector<ScoreMap>& maps) {
  std::vector<std::pair<std::string, double>> best;
  for (const ScoreMap& m : maps)
    if (const auto range = probability_range(m)) best.emplace_back(m.name, range->second);
  return best;
}

nlohmann::json stats_json(const RunSummary& s, const Tracker& tracker, const RunOptions& options) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : s.frames) {
    nlohmann::json jf = {{"frame", f.frame}, {"located", f.located}, {"ms", std::round(f.ms * 1000) / 1000}};
    jf["score"] = f.score ? nlohmann::json(*f.score) : nlohmann::json(nullptr);
    if (!f.best_candidate.empty()) {
      nlohmann::json best = nlohmann::json::object();
      for (const auto& [map, p] : f.best_candidate) best[map] = std::round(p * 1e6) / 1e6;
      jf["best_candidate"] = best;
    }
    frames.push_back(jf);
  }
  nlohmann::json summary = {{"frames", s.frames.size()},
                            {"fps", s.fps ? nlohmann::json(*s.fps) : nlohmann::json(nullptr)},
                            {"first_frame_s", s.first_frame_s},
                            {"tracking_s", s.tracking_s},
                            {"lost_frames", s.lost_frames},
                            {"reacquisitions", s.reacquisitions},
                            {"peak_rss_mb", s.peak_rss_mb}};
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, secs] : s.stage_times) stages[stage] = secs;
  summary["stage_s"] = stages;
  if (!s.damaged_frames.empty()) summary["damaged_frames"] = s.damaged_frames;
  if (s.frames_declared) summary["frames_declared"] = *s.frames_declared;
  nlohmann::json j = {{"tracker", s.tracker},    {"input", options.input}, {"seed", options.seed},
                      {"score_available", tracker.provides_score()}, {"summary", summary}, {"per_frame", frames}};
  if (!tracker.provides_score() && !options.score_note.empty()) j["score_note"] = options.score_note;
  return j;
}

// Indented JSON with one line per frame, so that long runs stay readable.
std::string format_stats(nlohmann::json j) {
  nlohmann::json per_frame = std::move(j["per_frame"]);
  j.erase("per_frame");
  // Paths need not be UTF-8 (Linux file names are bytes): invalid bytes become U+FFFD.
  constexpr auto kReplace = nlohmann::json::error_handler_t::replace;
  std::string text = j.dump(1, ' ', false, kReplace);
  text.pop_back();  // the closing brace
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  text += ",\n \"per_frame\": [";
  for (std::size_t i = 0; i < per_frame.size(); ++i) text += (i ? ",\n  " : "\n  ") + per_frame[i].dump(-1, ' ', false, kReplace);
  text += "\n ]\n}\n";
  return text;
}

// The last non-empty line of a message (some libraries' span several).
std::string last_line(const std::string& text) {
  std::string out;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out = text.substr(start, end - start);
    start = end + 1;
  }
  return out;
}

// What an exception from OpenCV or the engine says, on one line: OpenCV's
// what() starts with its version and source path, which the user cannot act on.
std::string describe(const std::exception& e) {
  if (const auto* cv_error = dynamic_cast<const cv::Exception*>(&e))
    return "OpenCV: " + last_line(cv_error->err) + (cv_error->func.empty() ? "" : " (in " + cv_error->func + ")");
  return last_line(e.what());
}

// One line of RunOptions::size_profile_out: the profile at frame `index`'s
// ground truth, if there is one.
void write_size_profile(LineWriter& out, const Tracker& tracker, const cv::Mat& frame, std::size_t index,
                        const std::vector<Box>& groundtruth) {
  const TrackerDiagnostics* d = tracker.diagnostics();
  if (!d || index > groundtruth.size() || !groundtruth[index - 1].valid()) return;
  const auto profile = d->size_profile(frame, groundtruth[index - 1]);
  if (profile.empty()) return;
  std::string line = std::to_string(index);
  for (const SizeScore& s : profile) line += cv::format(",%.4f", s.margin);
  out.write_line(line);
}

void finish_summary(RunSummary& s) {
  const std::size_t n = s.frames.size();
  s.fps = (n > 1 && s.tracking_s > 0) ? std::optional<double>(double(n - 1) / s.tracking_s) : std::nullopt;
  s.peak_rss_mb = peak_rss_mb();
}

}  // namespace

void check_video_output(const fs::path& file) {
  if (!video_fourcc(file)) fail(file, "unknown video format '" + file.extension().string() + "' (use .avi or .mp4)");
}

RunSummary run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options) {
  RunSummary summary;
  summary.tracker = tracker.name();
  if (!options.video_out.empty()) check_video_output(options.video_out);
  LineWriter boxes_out;
  if (!options.boxes_out.empty()) boxes_out = LineWriter(options.boxes_out);
  LineWriter sizes_out;
  if (!options.size_profile_out.empty()) {
    sizes_out = LineWriter(options.size_profile_out);
    std::string header = "frame";
    for (double f : size_profile_factors()) header += cv::format(",%.4f", f);
    sizes_out.write_line(header);
  }
  std::optional<VideoOutput> video;
  if (!options.video_out.empty()) video.emplace(options.video_out);
  const auto total = options.max_frames ? std::optional<std::size_t>(frames.size() ? std::min(*frames.size(), options.max_frames) : options.max_frames)
                                        : frames.size();

  auto finish = [&](const std::string& error) {
    finish_summary(summary);
    if (const TrackerDiagnostics* d = tracker.diagnostics()) summary.stage_times = d->stage_times();
    if (options.stats_out.empty()) return;
    auto j = stats_json(summary, tracker, options);
    if (!error.empty()) j["error"] = error;
    if (summary.interrupted_by) j["interrupted"] = signal_name(summary.interrupted_by);
    write_text_file(options.stats_out, format_stats(j));
  };
  // The video is finalised (playable) however the run ends.
  auto close_video = [&] {
    if (video) video->close();
  };
  auto warn = [&](const std::string& line) {
    if (options.warn) options.warn(line);
  };

  try {
    cv::Mat frame;
    std::size_t index = 0;
    bool ended = false;
    while (!options.max_frames || index < options.max_frames) {
      if (options.stop && options.stop->load()) {
        summary.interrupted_by = options.stop->load();
        break;
      }
      if (!frames.next(frame)) {
        ended = true;
        break;
      }
      ++index;
      if (const std::string w = frames.frame_warning(); !w.empty()) {
        summary.damaged_frames.push_back(index);
        warn(w);
      }
      FrameStat stat;
      stat.frame = index;
      Box box;
      const auto start = Clock::now();
      if (index == 1) {
        check_init_box(initial_box, frame.cols, frame.rows, options.init_source, BoxShown::kAsInFile);
        try {
          tracker.init(frame, initial_box);
        } catch (const Error&) {
          throw;
        } catch (const std::exception& e) {
          throw Error(options.init_source + ": " + tracker.name() + " cannot start on box " + format_file_box(initial_box) +
                      ": " + describe(e));
        }
        stat.ms = seconds_since(start) * 1000;
        summary.first_frame_s = stat.ms / 1000;
        box = initial_box;  // frame 1 is given, so it has no score
      } else {
        const TrackResult r = tracker.update(frame);
        stat.ms = seconds_since(start) * 1000;
        summary.tracking_s += stat.ms / 1000;
        stat.score = r.score;
        stat.located = r.located;
        box = r.box;
        if (const TrackerDiagnostics* d = tracker.diagnostics()) stat.best_candidate = best_candidates(d->score_maps());
        if (sizes_out.is_open()) write_size_profile(sizes_out, tracker, frame, index, options.groundtruth);
      }
      const auto& ranges = options.score_map_frames;
      if (!options.score_map_dir.empty() &&
          (ranges.empty() || std::any_of(ranges.begin(), ranges.end(),
                                         [&](const auto& r) { return r.first <= index && index <= r.second; })))
        write_score_maps(options.score_map_dir, index, frame,
                         tracker.diagnostics() ? tracker.diagnostics()->score_maps() : std::vector<ScoreMap>(), box);
      if (!stat.located) ++summary.lost_frames;
      if (stat.located && !summary.frames.empty() && !summary.frames.back().located) ++summary.reacquisitions;
      summary.boxes.push_back(box);
      summary.frames.push_back(stat);
      if (boxes_out.is_open()) boxes_out.write_line(format_file_box(box));
      if (video) {
        const Box* gt = index <= options.groundtruth.size() ? &options.groundtruth[index - 1] : nullptr;
        const double fps = index > 1 ? double(index - 1) / std::max(summary.tracking_s, 1e-9) : 0;
        annotate(frame, index, stat, box, gt, fps, tracker.name());
        video->write(frame, frames.fps());
      }
      if (options.progress) options.progress(index, total);
    }
    if (ended && frames.size() && index < *frames.size()) {
      summary.frames_declared = *frames.size();
      warn(options.input + ": the source announced " + std::to_string(*frames.size()) + " frames, " +
           std::to_string(index) + " could be decoded (truncated or damaged?)");
    }
    close_video();
  } catch (const std::exception& e) {
    // OpenCV's and oneDNN's exceptions become the usual one-line error, with
    // the stats and video of the frames so far kept.
    const std::string message = dynamic_cast<const Error*>(&e)
                                    ? std::string(e.what())
                                    : tracker.name() + " at frame " + std::to_string(summary.frames.size() + 1) +
                                          ": " + describe(e);
    try {
      close_video();
    } catch (const Error&) {
      // the first error is the one to report
    }
    finish(message);
    throw Error(message);
  }
  finish("");
  return summary;
}

}  // namespace ilnet
