// A timed wait that does not count the time its process spent stopped.
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace langground {

// Waits until done() for up to `timeout` of this process's running time: a stretch in which the
// process was stopped (SIGSTOP, a debugger; an embedded server stops with it) cannot have
// delivered a reply, so it does not count against the timeout.
template <class Done>
bool wait_running_time(std::condition_variable& cv, std::unique_lock<std::mutex>& lock,
                       std::chrono::milliseconds timeout, Done done) {
  using Clock = std::chrono::steady_clock;
  const Clock::duration slice_max = std::chrono::milliseconds(100);
  const Clock::duration stopped = std::chrono::milliseconds(1000);  // a wake-up this late is a stop, not load
  Clock::duration left = timeout;
  while (!done()) {
    if (left <= Clock::duration::zero()) return false;
    const Clock::duration slice = std::min(left, slice_max);
    const auto before = Clock::now();
    cv.wait_for(lock, slice, done);
    const Clock::duration took = Clock::now() - before;
    left -= took > slice + stopped ? slice : took;
  }
  return true;
}

}  // namespace langground
