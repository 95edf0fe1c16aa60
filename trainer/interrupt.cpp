#include "trainer/interrupt.h"

#include <csignal>
#include <cstdint>
#include <ctime>

namespace langground::trainer {
namespace {

// Lock-free atomics are safe to store from a signal handler; one flag per process is inherent.
std::atomic<bool> interrupt_requested{false};
std::atomic<int64_t> first_signal_ns{0};  // CLOCK_MONOTONIC of the first signal, 0 before it
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int64_t>::is_always_lock_free);

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // async-signal-safe
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void on_signal(int sig) {
  const int64_t now = monotonic_ns();
  int64_t first = 0;
  if (first_signal_ns.compare_exchange_strong(first, now)) {  // the first request
    interrupt_requested.store(true);
    return;
  }
  if (now - first < static_cast<int64_t>(kSameRequestSeconds * 1e9)) return;  // the same request again
  // A second request: end the process as the signal would have without the handler.
  signal(sig, SIG_DFL);
  raise(sig);
}

}  // namespace

const std::atomic<bool>& install_interrupt_flag() {
  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sa.sa_flags = SA_RESTART;  // DDS and file I/O in other threads carry on undisturbed
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return interrupt_requested;
}

}  // namespace langground::trainer
