#include "util/deep_stack.hpp"

#include <pthread.h>

#include <cstring>
#include <exception>
#include <string>

#include "ilnet/error.hpp"

namespace ilnet {

namespace {

struct Call {
  const std::function<void()>* fn;
  std::exception_ptr error;
};

void* run_call(void* arg) {
  auto* call = static_cast<Call*>(arg);
  try {
    (*call->fn)();
  } catch (...) {
    call->error = std::current_exception();
  }
  return nullptr;
}

}  // namespace

void call_with_stack(std::size_t stack_bytes, const std::function<void()>& fn) {
  Call call{&fn, nullptr};
  pthread_attr_t attr;
  if (int e = pthread_attr_init(&attr)) throw Error(std::string("cannot start a thread: ") + std::strerror(e));
  int e = pthread_attr_setstacksize(&attr, stack_bytes);
  pthread_t thread;
  if (!e) e = pthread_create(&thread, &attr, run_call, &call);
  pthread_attr_destroy(&attr);
  if (e)
    throw Error("cannot start a thread with a " + std::to_string(stack_bytes >> 20) + " MiB stack: " + std::strerror(e));
  pthread_join(thread, nullptr);
  if (call.error) std::rethrow_exception(call.error);
}

}  // namespace ilnet
