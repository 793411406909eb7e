#pragma once
// Scoped OpenMP team size for the calling thread, and a team size that
// yields to other work on the machine.
#include <cstddef>

namespace ilnet {

// Sets the calling thread's OpenMP team size (nthreads-var, a per-thread
// setting) to `threads` for the scope's lifetime and restores it after;
// threads <= 0 changes nothing. oneDNN's primitives size their work split
// when they are created, so a tracker creates and runs its primitives under
// the same count.
class OmpThreadScope {
 public:
  explicit OmpThreadScope(int threads);
  ~OmpThreadScope();
  OmpThreadScope(const OmpThreadScope&) = delete;
  OmpThreadScope& operator=(const OmpThreadScope&) = delete;

 private:
  int previous_ = 0;
};

// Runnable tasks of the whole system, other than the calling thread, that
// compete for this process's CPUs now: from the kernel's instantaneous count
// of runnable tasks (/proc/loadavg), less the online CPUs outside this
// process's affinity mask (the scheduler fills those first). 0 when it cannot
// be read.
int contending_tasks();

// The team size for the next call of a tracker whose team may grow to `most`:
// `most` less the tasks contending for the CPUs, at least 1. A team of 2 on
// 2 CPUs beside one busy process waits at every parallel region for its
// descheduled half (OpenMP's static work split), so 1 thread is faster there.
// The count is the median of the last 5 samples, so a task that runs for a
// moment does not change the team.
class AdaptiveTeam {
 public:
  explicit AdaptiveTeam(int most);
  int next();

 private:
  static constexpr int kSamples = 5;
  int most_;
  int samples_[kSamples] = {};
  std::size_t taken_ = 0;
};

}  // namespace ilnet
