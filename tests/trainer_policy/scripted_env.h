// A tiny scripted EnvBatch for policy tests: episodes whose correct action is named by the
// instruction ("turn left" -> 0, "turn right" -> 1, "go forward" -> 2). Frames are noise (unless
// set_paid_by_first_frame): only the instruction, through the gated attention, tells the actions
// apart. One-step episodes by default; with `episode_steps` L > 1 every step's action counts but
// the reward (the fraction of correct actions, a success when all are) comes only at the last
// step, 0 before, so the credit has to travel back through the returns. `set_final_reward(r)` makes that last reward r whatever
// the actions were, so the true values depend on the step alone (a regression target, not a policy).
// `set_paid_by_first_frame()` makes the true values depend on memory too: see there.
// `set_ground_truth()` gives each result a layout's ground truth for the target head: see there.
#pragma once

#include <algorithm>
#include <chrono>
#include <optional>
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
  ScriptedEnvBatch(size_t n, int size, int episode_steps = 1)
      : n_(n),
        size_(size),
        episode_steps_(episode_steps),
        results_(n),
        correct_(n),
        correct_so_far_(n),
        white_start_(n) {}
  size_t size() const override { return n_; }
  const std::vector<StepResult>& reset(uint64_t seed) override {
    rng_.seed(seed);
    for (size_t e = 0; e < n_; ++e) new_episode(e, results_[e]);
    return results_;
  }
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
    for (size_t e = 0; e < n_; ++e) {
      const int t = results_[e].observation.step;
      correct_so_far_[e] = (t == 0 ? 0 : correct_so_far_[e]) + (actions[e] == correct_[e]);
      if (t + 1 < episode_steps_) {  // the same frame (or grey) and instruction, one step on, no reward yet
        auto& rgb = results_[e].observation.rgb;
        results_[e].observation.step = t + 1;
        if (paid_by_first_frame_) std::fill(rgb.begin(), rgb.end(), 0x80);
        results_[e].reward = 0.0;
        results_[e].terminated = false;  // the result still holds the last episode's end
        results_[e].info.success = false;
        continue;
      }
      const bool ok = correct_so_far_[e] == episode_steps_;
      const double reward = paid_by_first_frame_ ? (white_start_[e] ? 1.0 : 0.0)
                            : final_reward_        ? *final_reward_
                            : episode_steps_ == 1  ? (ok ? 1.0 : -0.2)
                                                   : double(correct_so_far_[e]) / episode_steps_;
      new_episode(e, results_[e]);
      results_[e].reward = reward;
      results_[e].terminated = true;
      results_[e].info.success = ok;
    }
    ++steps_;
    return results_;
  }
  long steps() const { return steps_; }
  // A slower env (each step sleeps), to make workers' rollouts take different times.
  void set_step_delay(std::chrono::microseconds delay) { delay_ = delay; }
  void set_final_reward(double reward) { final_reward_ = reward; }
  // Each episode's first frame is white or black (even odds) and its later frames are grey; its
  // last step pays 1 after a white first frame and 0 after a black one, whatever the actions. Past
  // the first step only the recurrent state knows what the episode will pay. Overrides
  // set_final_reward.
  void set_paid_by_first_frame() { paid_by_first_frame_ = true; }
  // Three objects ahead of the agent, slot k the k-th from the left, and the correct one the
  // instruction's action index: the target head's label is that index.
  void set_ground_truth() { ground_truth_ = true; }

 private:
  void new_episode(size_t e, StepResult& r) {
    correct_[e] = static_cast<int>(rng_() % 3);
    r = StepResult{};
    r.observation.width = r.observation.height = size_;
    r.observation.rgb.resize(static_cast<size_t>(size_) * size_ * 3);
    if (paid_by_first_frame_) {
      white_start_[e] = rng_() & 1;
      std::fill(r.observation.rgb.begin(), r.observation.rgb.end(), white_start_[e] ? 0xFF : 0x00);
    } else {
      for (auto& b : r.observation.rgb) b = static_cast<uint8_t>(rng_() & 0xFF);
    }
    r.observation.instruction = instructions()[correct_[e]];
    r.observation.step = 0;
    if (ground_truth_) {
      GroundTruth& t = r.info.truth;
      t.agent_angle_deg = 90;  // facing +y, so a smaller x is further left
      for (int k = 0; k < 3; ++k) t.objects.push_back({k, "object", k - 1.0, 5.0});
      t.correct_slot = t.correct_class = t.instruction_index = correct_[e];
    }
  }
  size_t n_;
  int size_;
  int episode_steps_;
  std::mt19937_64 rng_;
  std::vector<StepResult> results_;
  std::vector<int> correct_;
  std::vector<int> correct_so_far_;
  long steps_ = 0;
  std::chrono::microseconds delay_{0};
  std::optional<double> final_reward_;  // unset: the reward scores the actions
  bool paid_by_first_frame_ = false;
  bool ground_truth_ = false;
  std::vector<char> white_start_;
};

}  // namespace langground::trainer::testing
