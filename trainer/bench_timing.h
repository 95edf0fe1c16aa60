// Timing helper shared by the benchmark commands: the median of repeated runs after a warm-up,
// so one preempted iteration on a busy machine does not move the number.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

namespace langground::trainer {

template <typename F>
double median_seconds(int64_t warmup, int64_t iters, F&& f) {
  for (int64_t i = 0; i < warmup; ++i) f();
  std::vector<double> t;
  for (int64_t i = 0; i < iters; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace langground::trainer
