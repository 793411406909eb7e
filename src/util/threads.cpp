#include "threads.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include <omp.h>

#include "ilnet/threads.hpp"

namespace ilnet {

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, int(std::thread::hardware_concurrency()));
}

int contending_tasks() {
  // "0.84 1.57 1.87 2/345 12345": the fourth field is runnable/total tasks,
  // the caller included.
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return 0;
  double a, b, c;
  int runnable = 0, total = 0;
  const int fields = std::fscanf(f, "%lf %lf %lf %d/%d", &a, &b, &c, &runnable, &total);
  std::fclose(f);
  if (fields != 5 || runnable < 1) return 0;
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  const int elsewhere = online > 0 ? std::max(0, int(online) - available_cpus()) : 0;
  return std::max(0, runnable - 1 - elsewhere);
}

AdaptiveTeam::AdaptiveTeam(int most) : most_(std::max(1, most)) {}

int AdaptiveTeam::next() {
  samples_[taken_++ % kSamples] = contending_tasks();
  const int n = int(std::min<std::size_t>(taken_, kSamples));
  // The median (upper for an even count); nth_element, as GCC 12 warns about
  // std::sort's unreachable large-array branch on a five-element array.
  int sorted[kSamples];
  std::copy(samples_, samples_ + n, sorted);
  std::nth_element(sorted, sorted + n / 2, sorted + n);
  return std::clamp(most_ - sorted[n / 2], 1, most_);
}

OmpThreadScope::OmpThreadScope(int threads) {
  if (threads <= 0) return;
  previous_ = omp_get_max_threads();
  if (previous_ != threads) omp_set_num_threads(threads);
  else previous_ = 0;
}

OmpThreadScope::~OmpThreadScope() {
  if (previous_ > 0) omp_set_num_threads(previous_);
}

}  // namespace ilnet
