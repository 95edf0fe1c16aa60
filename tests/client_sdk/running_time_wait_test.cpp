#include "client_sdk/src/running_time_wait.h"

#include <thread>

#include <gtest/gtest.h>

namespace langground {
namespace {

using namespace std::chrono_literals;

TEST(RunningTimeWait, ReturnsAtOnceWhenDoneAndTimesOutWhenNot) {
  std::mutex mu;
  std::condition_variable cv;
  std::unique_lock<std::mutex> lock(mu);
  EXPECT_TRUE(wait_running_time(cv, lock, 0ms, [] { return true; }));
  const auto before = std::chrono::steady_clock::now();
  EXPECT_FALSE(wait_running_time(cv, lock, 250ms, [] { return false; }));
  EXPECT_GE(std::chrono::steady_clock::now() - before, 250ms);
}

TEST(RunningTimeWait, AWakeUpHeldOffLikeAStoppedProcessDoesNotUseUpTheTimeout) {
  // The waiter cannot wake while another thread holds the mutex: from its side that is the same
  // as having been stopped. Held 1.5 s against a 500 ms timeout, then the reply comes 100 ms later.
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  bool waiting = false;
  bool result = false;
  std::thread waiter([&] {
    std::unique_lock<std::mutex> lock(mu);
    waiting = true;
    cv.notify_all();
    result = wait_running_time(cv, lock, 500ms, [&] { return done; });
  });
  {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return waiting; });
    std::this_thread::sleep_for(1500ms);  // the waiter's slice ends in here; it wakes 1.4 s late
  }
  std::this_thread::sleep_for(100ms);
  {
    std::lock_guard<std::mutex> lock(mu);
    done = true;
  }
  cv.notify_all();
  waiter.join();
  EXPECT_TRUE(result) << "the held-off stretch counted against the timeout";
}

}  // namespace
}  // namespace langground
