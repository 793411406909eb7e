#pragma once
// Running one tracker over one input: the loop behind `ilnet track` and each
// job of `ilnet eval`.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ilnet/box.hpp"
#include "ilnet/data.hpp"
#include "ilnet/tracker.hpp"

namespace ilnet {

struct FrameStat {
  std::size_t frame = 0;         // 1-based
  std::optional<double> score;   // empty when the tracker gives none
  bool located = true;
  double ms = 0;                 // wall time of init (frame 1) or update
  // The highest object probability among the candidates of each of the
  // frame's score maps (Tracker::diagnostics()->score_maps(); ILNET:
  // "coarse", "fine"), so a loss can be read from the stats: a frame whose
  // best coarse candidate is far below 0.5 had no candidate the head knew.
  // Empty for trackers without score maps and for frame 1.
  std::vector<std::pair<std::string, double>> best_candidate;
};

struct RunSummary {
  std::string tracker;
  std::vector<Box> boxes;        // frame 1 = the initial box
  std::vector<FrameStat> frames;
  double first_frame_s = 0;      // init time
  double tracking_s = 0;         // sum of update times (frames 2..N)
  std::optional<double> fps;     // (N - 1) / tracking_s; empty when N < 2
  std::size_t lost_frames = 0;   // frames with located == false
  std::size_t reacquisitions = 0;  // located frames right after a lost one: the target found again
  double peak_rss_mb = 0;        // peak resident memory of the process so far
  StageTimes stage_times;
  std::vector<std::size_t> damaged_frames;    // 1-based frames decoded from a damaged file (e.g. a cut JPEG)
  std::optional<std::size_t> frames_declared; // what the source announced, when it fell short of it
  int interrupted_by = 0;        // the signal that stopped the run early (RunOptions::stop), 0 if none
};

struct RunOptions {
  std::filesystem::path boxes_out;   // OTB box file (1-based), one line a frame, flushed each frame
  std::filesystem::path stats_out;   // JSON stats, written at the end and on error
  std::filesystem::path video_out;   // annotated video (.avi: MJPG, .mp4: mp4v)
  std::vector<Box> groundtruth;      // drawn on the video when given
  // The tracker's score maps (Tracker::diagnostics()->score_maps()) of the frames in
  // score_map_frames (inclusive 1-based ranges; empty: every frame), drawn
  // over the frame as score_map_dir/frame_NNNNNN_<map>.png.
  std::filesystem::path score_map_dir;
  std::vector<std::pair<std::size_t, std::size_t>> score_map_frames;
  // The tracker's size profile (TrackerDiagnostics::size_profile) at each
  // frame's box in `groundtruth` (frames 2.., where the truth is a valid
  // box and the tracker has one), taken after the frame's update(), as CSV:
  // a header `frame,<factors>`, then the frame and the object head's
  // margins, one line a frame, flushed.
  std::filesystem::path size_profile_out;
  std::size_t max_frames = 0;        // 0: all
  std::uint64_t seed = 0;            // recorded in the stats
  std::string input;                 // recorded in the stats
  std::string init_source = "initial box";  // names the initial box in error messages
  std::string score_note;            // why there is no score (TrackerInfo::score_note), for the stats
  std::function<void(std::size_t done, std::optional<std::size_t> total)> progress;
  std::function<void(const std::string&)> warn;  // one line per problem that does not stop the run
  // Checked before each frame: a non-zero value (a signal number, set by the
  // application's handler) ends the run there, as if the input had ended.
  const std::atomic<int>* stop = nullptr;
};

// Requires: initial_box valid and overlapping frame 1. Guarantees: boxes_out holds one line per processed frame even when
// a later frame fails or the run is stopped; stats_out and video_out are
// written and finalised in every case (stats with "error" or "interrupted"
// set). Throws ilnet::Error on bad input or any failure of a tracker, OpenCV
// or the engine (one line, naming the file where there is one), after writing
// what it has.
RunSummary run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options);

// Throws ilnet::Error unless `file` names a video format run_tracker writes.
void check_video_output(const std::filesystem::path& file);

// Peak resident set size of this process in MiB.
double peak_rss_mb();

}  // namespace ilnet
