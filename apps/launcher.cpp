// ilnet: sets how OpenMP threads wait, then runs the program proper
// (ilnet-core, beside this file) with the same arguments.
//
// OpenMP threads that finish their part of a parallel region early spin
// before they sleep: libgomp's default is ~300000 spins (a few ms). Beside a
// busy process on as many cores as threads, that spinning takes the CPU from
// the thread everyone waits for: ILNET on 2 cores ran 3x slower beside one
// busy process and 40x slower beside two. A short spin (GOMP_SPINCOUNT below)
// keeps most of the speed alone, where oneDNN's regions follow each other
// within microseconds, and sleeps soon under load (README, "Threads and
// load"). libgomp reads these variables only when it is loaded,
// before main() of any program linked with it, so they must be set before
// that program starts: here. A policy the user set is left alone.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

constexpr const char* kSpinCount = "3000";  // a few tens of microseconds; measured in README, "Threads and load"

std::string own_directory() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string path(buf, std::size_t(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

}  // namespace

int main(int, char** argv) {
  if (!std::getenv("OMP_WAIT_POLICY") && !std::getenv("GOMP_SPINCOUNT")) setenv("GOMP_SPINCOUNT", kSpinCount, 1);
  const std::string core = own_directory() + "/ilnet-core";
  execv(core.c_str(), argv);
  std::fprintf(stderr, "ilnet: error: cannot run %s: %s\n", core.c_str(), std::strerror(errno));
  return 1;
}
