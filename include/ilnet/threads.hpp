#pragma once
// Thread counts. The library never changes a process-wide setting on its own:
// a tracker built with TrackerOptions::threads = N runs its OpenMP work
// (oneDNN and the heads) with N threads on the thread that calls it, and
// leaves that thread's setting as it found it.
namespace ilnet {

// The number of CPUs this process may run on (its sched_getaffinity mask;
// the hardware count if that cannot be read). At least 1.
int available_cpus();

}  // namespace ilnet
