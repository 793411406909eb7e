#pragma once
// OpenCV's correlation-filter trackers behind the ilnet::Tracker interface.
#include <memory>

#include <opencv2/tracking.hpp>

#include "ilnet/tracker.hpp"

namespace ilnet {

// Which OpenCV tracker to wrap. Both are deterministic and give no confidence
// score (TrackerCSRT / TrackerKCF::update only say whether they located the
// target), so TrackResult::score stays empty.
enum class OpenCvTrackerKind { kCsrt, kKcf };

// OpenCV's own parameter structs, with OpenCV's defaults. Note that KCF's
// default detect_thresh (0.5) makes it report a loss, and stop updating, as
// soon as its peak response dips under 0.5, which happens within a few frames
// on small targets (OTB Couple); lower it for a KCF that never gives up.
struct OpenCvTrackerParams {
  OpenCvTrackerKind kind = OpenCvTrackerKind::kCsrt;
  cv::TrackerCSRT::Params csrt;
  cv::TrackerKCF::Params kcf;
};

std::unique_ptr<Tracker> make_opencv_tracker(const OpenCvTrackerParams& params);

// Why the tracker gives no score (TrackerInfo::score_note).
std::string opencv_score_note(OpenCvTrackerKind kind);

}  // namespace ilnet
