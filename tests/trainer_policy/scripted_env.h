// A tiny scripted EnvBatch for policy tests: one-step episodes whose correct action is named by
// the instruction ("turn left" -> 0, "turn right" -> 1, "go forward" -> 2). Frames are noise:
// only the instruction, through the gated attention, tells the actions apart.
#pragma once

#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "trainer/policy/env_batch.h"

namespace langground::trainer::testing {

class ScriptedEnvBatch : public EnvBatch {
 public:
  static const std::vector<std::string>& instructions() {
    static const std::vector<std::string> k{"turn left", "turn right", "go forward"};
    return k;
  }
  ScriptedEnvBatch(size_t n, int size) : n_(n), size_(size), results_(n), correct_(n) {}
  size_t size() const override { return n_; }
  const std::vector<StepResult>& reset(uint64_t seed) override {
    rng_.seed(seed);
    for (size_t e = 0; e < n_; ++e) new_episode(e, results_[e]);
    return results_;
  }
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
    for (size_t e = 0; e < n_; ++e) {
      const bool ok = actions[e] == correct_[e];
      new_episode(e, results_[e]);
      results_[e].reward = ok ? 1.0 : -0.2;
      results_[e].terminated = true;
      results_[e].info.success = ok;
    }
    ++steps_;
    return results_;
  }
  long steps() const { return steps_; }
  // A slower env (each step sleeps), to make workers' rollouts take different times.
  void set_step_delay(std::chrono::microseconds delay) { delay_ = delay; }

 private:
  void new_episode(size_t e, StepResult& r) {
    correct_[e] = static_cast<int>(rng_() % 3);
    r = StepResult{};
    r.observation.width = r.observation.height = size_;
    r.observation.rgb.resize(static_cast<size_t>(size_) * size_ * 3);
    for (auto& b : r.observation.rgb) b = static_cast<uint8_t>(rng_() & 0xFF);
    r.observation.instruction = instructions()[correct_[e]];
    r.observation.step = 0;
  }
  size_t n_;
  int size_;
  std::mt19937_64 rng_;
  std::vector<StepResult> results_;
  std::vector<int> correct_;
  long steps_ = 0;
  std::chrono::microseconds delay_{0};
};

}  // namespace langground::trainer::testing
