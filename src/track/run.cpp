// The tracking loop: frames in, boxes / stats / annotated video out.
#include "ilnet/run.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ilnet/error.hpp"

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
  if (gt && gt->valid()) cv::rectangle(frame, to_rect(from_otb(*gt)), cv::Scalar(0, 200, 0), 2);
  const cv::Scalar color = stat.located ? cv::Scalar(0, 220, 255) : cv::Scalar(0, 0, 255);
  cv::rectangle(frame, to_rect(from_otb(box)), color, 2);
  char text[160];
  const std::string score = stat.score ? cv::format("%.2f", *stat.score) : std::string("n/a");
  std::snprintf(text, sizeof text, "%s  #%zu  score %s  %.1f fps%s", tracker.c_str(), index, score.c_str(), fps,
                stat.located ? "" : "  LOST");
  cv::putText(frame, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(frame, text, {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::VideoWriter open_writer(const fs::path& file, cv::Size size, double fps) {
  ensure_parent_folder(file);
  std::string ext = file.extension().string();
  const int fourcc = (ext == ".avi") ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  cv::VideoWriter writer(file.string(), cv::CAP_FFMPEG, fourcc, fps > 0 ? fps : 25.0, size);
  if (!writer.isOpened()) fail(file, "cannot be written as a video (use .avi or .mp4)");
  return writer;
}

nlohmann::json stats_json(const RunSummary& s, const Tracker& tracker, const RunOptions& options) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : s.frames) {
    nlohmann::json jf = {{"frame", f.frame}, {"located", f.located}, {"ms", std::round(f.ms * 1000) / 1000}};
    jf["score"] = f.score ? nlohmann::json(*f.score) : nlohmann::json(nullptr);
    frames.push_back(jf);
  }
  nlohmann::json summary = {{"frames", s.frames.size()},
                            {"fps", s.fps},
                            {"first_frame_s", s.first_frame_s},
                            {"tracking_s", s.tracking_s},
                            {"lost_frames", s.lost_frames},
                            {"peak_rss_mb", s.peak_rss_mb}};
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, secs] : s.stage_times) stages[stage] = secs;
  summary["stage_s"] = stages;
  nlohmann::json j = {{"tracker", s.tracker},    {"input", options.input}, {"seed", options.seed},
                      {"score_available", tracker.provides_score()}, {"summary", summary}, {"per_frame", frames}};
  if (!tracker.provides_score()) j["score_note"] = tracker.score_note();
  return j;
}

// Indented JSON with one line per frame, so that long runs stay readable.
std::string format_stats(nlohmann::json j) {
  nlohmann::json per_frame = std::move(j["per_frame"]);
  j.erase("per_frame");
  std::string text = j.dump(1);
  text.pop_back();  // the closing brace
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  text += ",\n \"per_frame\": [";
  for (std::size_t i = 0; i < per_frame.size(); ++i) text += (i ? ",\n  " : "\n  ") + per_frame[i].dump();
  text += "\n ]\n}\n";
  return text;
}

void finish_summary(RunSummary& s) {
  const std::size_t n = s.frames.size();
  s.fps = (n > 1 && s.tracking_s > 0) ? double(n - 1) / s.tracking_s : 0;
  s.peak_rss_mb = peak_rss_mb();
}

}  // namespace

RunSummary run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options) {
  RunSummary summary;
  summary.tracker = tracker.name();
  std::ofstream boxes_out;
  if (!options.boxes_out.empty()) {
    ensure_parent_folder(options.boxes_out);
    boxes_out.open(options.boxes_out);
    if (!boxes_out) fail(options.boxes_out, "cannot be written");
  }
  cv::VideoWriter writer;
  const auto total = options.max_frames ? std::optional<std::size_t>(frames.size() ? std::min(*frames.size(), options.max_frames) : options.max_frames)
                                        : frames.size();

  auto write_stats_now = [&](const std::string& error) {
    if (options.stats_out.empty()) return;
    finish_summary(summary);
    summary.stage_times = tracker.stage_times();
    auto j = stats_json(summary, tracker, options);
    if (!error.empty()) j["error"] = error;
    write_text_file(options.stats_out, format_stats(j));
  };

  try {
    cv::Mat frame;
    std::size_t index = 0;
    while ((!options.max_frames || index < options.max_frames) && frames.next(frame)) {
      ++index;
      FrameStat stat;
      stat.frame = index;
      Box box;
      const auto start = Clock::now();
      if (index == 1) {
        check_file_box(initial_box, frame.cols, frame.rows, options.init_source);
        tracker.init(frame, from_otb(initial_box));
        stat.ms = seconds_since(start) * 1000;
        summary.first_frame_s = stat.ms / 1000;
        box = initial_box;  // frame 1 is given, so it has no score
      } else {
        const TrackResult r = tracker.update(frame);
        stat.ms = seconds_since(start) * 1000;
        summary.tracking_s += stat.ms / 1000;
        stat.score = r.score;
        stat.located = r.located;
        box = to_otb(r.box);
      }
      if (!stat.located) ++summary.lost_frames;
      summary.boxes.push_back(box);
      summary.frames.push_back(stat);
      if (boxes_out.is_open()) {
        boxes_out << format_box(box) << "\n";
        boxes_out.flush();
        if (!boxes_out) fail(options.boxes_out, "write failed");
      }
      if (!options.video_out.empty()) {
        if (!writer.isOpened()) writer = open_writer(options.video_out, frame.size(), frames.fps());
        const Box* gt = index <= options.groundtruth.size() ? &options.groundtruth[index - 1] : nullptr;
        const double fps = index > 1 ? double(index - 1) / std::max(summary.tracking_s, 1e-9) : 0;
        annotate(frame, index, stat, box, gt, fps, tracker.name());
        writer.write(frame);
      }
      if (options.progress) options.progress(index, total);
    }
  } catch (const Error& e) {
    write_stats_now(e.what());
    throw;
  }
  write_stats_now("");
  finish_summary(summary);
  summary.stage_times = tracker.stage_times();
  return summary;
}

}  // namespace ilnet
