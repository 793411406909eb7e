#pragma once
// Scoped OpenMP team size for the calling thread.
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

}  // namespace ilnet
