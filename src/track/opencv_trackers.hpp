#pragma once
// OpenCV's correlation-filter trackers behind the ilnet::Tracker interface.
#include <memory>

#include "ilnet/tracker.hpp"

namespace ilnet {

// Which OpenCV tracker to wrap. Both are deterministic and give no confidence
// score (TrackerCSRT / TrackerKCF::update only say whether they located the
// target), so TrackResult::score stays empty.
enum class OpenCvTrackerKind { kCsrt, kKcf };

struct OpenCvTrackerParams {
  OpenCvTrackerKind kind = OpenCvTrackerKind::kCsrt;
};

std::unique_ptr<Tracker> make_opencv_tracker(const OpenCvTrackerParams& params);

}  // namespace ilnet
