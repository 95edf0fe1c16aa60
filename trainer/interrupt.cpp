#include "trainer/interrupt.h"

#include <csignal>

namespace langground::trainer {
namespace {

// A lock-free atomic is safe to store from a signal handler; one flag per process is inherent.
std::atomic<bool> interrupt_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

void on_signal(int sig) {
  interrupt_requested.store(true);
  struct sigaction dfl = {};
  dfl.sa_handler = SIG_DFL;
  sigaction(sig, &dfl, nullptr);  // the next one is not caught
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
