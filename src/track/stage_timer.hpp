#pragma once
// Per-stage wall time of the CNN trackers (stage::, the rows of the paper's
// Table I and the parts of the first frame).
#include <chrono>

#include "ilnet/tracker.hpp"

namespace ilnet::track {

// Times consecutive stages of one scope: next() ends the stage running and
// starts another; the last one ends with the scope.
class StageLaps {
 public:
  using Clock = std::chrono::steady_clock;
  StageLaps(StageTimes& times, const char* first) : times_(times), stage_(first), start_(Clock::now()) {}
  ~StageLaps() { end(); }
  void next(const char* stage) {
    end();
    stage_ = stage;
  }
  StageLaps(const StageLaps&) = delete;
  StageLaps& operator=(const StageLaps&) = delete;

 private:
  void end() {
    const auto now = Clock::now();
    times_[stage_] += std::chrono::duration<double>(now - start_).count();
    start_ = now;
  }
  StageTimes& times_;
  const char* stage_;
  Clock::time_point start_;
};

// Adds the wall time of its scope to one stage.
class StageTimer : private StageLaps {
 public:
  using StageLaps::StageLaps;
};

}  // namespace ilnet::track
