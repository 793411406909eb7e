#include "threads.hpp"

#include <sched.h>

#include <algorithm>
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
