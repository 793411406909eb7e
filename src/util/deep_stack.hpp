#pragma once
// Runs a deeply recursive function on a thread of its own with a stack large
// enough for it, so that recursion bounded by an input limit (a model graph's
// depth) cannot overflow the caller's stack, which may be small (a worker
// thread) or fill faster (sanitizer builds use several times more stack per
// frame).
#include <cstddef>
#include <functional>

namespace ilnet {

// Requires: stack_bytes >= 1 MiB. Guarantees: fn has run to its end on a
// thread with a stack of stack_bytes, and the caller waited for it; an
// exception fn threw is rethrown here. Throws ilnet::Error when the thread
// cannot be created.
void call_with_stack(std::size_t stack_bytes, const std::function<void()>& fn);

}  // namespace ilnet
