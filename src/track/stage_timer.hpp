#pragma once
// Per-stage wall time of the CNN trackers (stage::, the rows of the paper's Table I).
#include <chrono>

#include "ilnet/tracker.hpp"

namespace ilnet::track {

// Adds the wall time of its scope to one stage.
class StageTimer {
 public:
  using Clock = std::chrono::steady_clock;
  StageTimer(StageTimes& times, const char* stage) : times_(times), stage_(stage), start_(Clock::now()) {}
  ~StageTimer() { times_[stage_] += std::chrono::duration<double>(Clock::now() - start_).count(); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  StageTimes& times_;
  const char* stage_;
  Clock::time_point start_;
};

// Times consecutive stages of one scope: next() ends the stage running and
// starts another; the last one ends with the scope.
class StageLaps {
 public:
  StageLaps(StageTimes& times, const char* first) : times_(times), stage_(first), start_(StageTimer::Clock::now()) {}
  ~StageLaps() { end(); }
  void next(const char* stage) {
    end();
    stage_ = stage;
  }
  StageLaps(const StageLaps&) = delete;
  StageLaps& operator=(const StageLaps&) = delete;

 private:
  void end() {
    const auto now = StageTimer::Clock::now();
    times_[stage_] += std::chrono::duration<double>(now - start_).count();
    start_ = now;
  }
  StageTimes& times_;
  const char* stage_;
  StageTimer::Clock::time_point start_;
};

}  // namespace ilnet::track
