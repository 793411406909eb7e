#pragma once
// SIGINT / SIGTERM stop a run between frames, so that what was tracked is
// written and finalised: the first signal asks, a second one ends the process.
#include <atomic>

namespace ilnet::app {

// Installs the handlers (once) and returns the flag they set: the signal's
// number, 0 until one arrives. Pass it as RunOptions::stop / EvalOptions::stop.
const std::atomic<int>& stop_on_signals();

// 128 + the signal's number: the shell's exit status for a process ended by it.
inline int exit_code_for_signal(int sig) { return 128 + sig; }

}  // namespace ilnet::app
