#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <string>

#include <torch/torch.h>

#include "scripted_env.h"
#include "trainer/policy/evaluate.h"
#include "trainer/policy/observation.h"
#include "trainer/policy/policy_net.h"
#include "trainer/policy/scripted_agent.h"
#include "trainer/policy/vocabulary.h"

namespace langground::trainer {
namespace {

TEST(Evaluate, CountsEveryEpisodeExactly) {
  testing::ScriptedEnvBatch envs(7, 8);
  // Always turns left: right exactly in the "turn left" episodes.
  auto choose = [](const std::vector<StepResult>& obs, std::vector<int>& actions) {
    for (size_t e = 0; e < obs.size(); ++e) actions[e] = obs[e].observation.instruction.empty() ? 1 : 0;  // always "left"
  };
  EvalResult r = run_episodes(envs, 500, 5, choose);
  EXPECT_EQ(r.episodes, 500);
  int left = 0, total = 0;
  for (const auto& [text, s] : r.per_instruction) {
    total += s.episodes;
    if (text == "turn left") {
      left = s.episodes;
      EXPECT_EQ(s.successes, s.episodes);
    } else {
      EXPECT_EQ(s.successes, 0);
    }
  }
  EXPECT_EQ(total, 500);
  EXPECT_EQ(r.successes, left);
  EXPECT_DOUBLE_EQ(r.accuracy, left / 500.0);
  EXPECT_DOUBLE_EQ(r.mean_steps, 1.0);
  EXPECT_LE(r.ci_low, r.accuracy);
  EXPECT_GE(r.ci_high, r.accuracy);
  // 500 one-step episodes over 7 envs: each env ran its share, no more.
  EXPECT_GE(envs.steps(), 500 / 7);
  EXPECT_LE(envs.steps(), 500 / 7 + 1);
}

// Wrong "go forward" steps run out of time instead of touching an object.
class TimeoutOnWrongForward : public testing::ScriptedEnvBatch {
 public:
  using ScriptedEnvBatch::ScriptedEnvBatch;
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    out_ = ScriptedEnvBatch::step(actions);
    for (size_t e = 0; e < out_.size(); ++e)
      if (actions[e] == 2 && !out_[e].info.success) out_[e].terminated = false, out_[e].truncated = true;
    return out_;
  }

 private:
  std::vector<StepResult> out_;
};

TEST(Evaluate, SplitsFailuresIntoWrongObjectAndTimeouts) {
  TimeoutOnWrongForward envs(5, 8);
  // Even envs always "go forward", odd ones always "turn right".
  auto choose = [](const std::vector<StepResult>&, std::vector<int>& actions) {
    for (size_t e = 0; e < actions.size(); ++e) actions[e] = e % 2 ? 1 : 2;
  };
  EvalResult r = run_episodes(envs, 300, 3, choose);
  EXPECT_EQ(r.successes + r.wrong_object + r.timeouts, r.episodes);
  EXPECT_GT(r.timeouts, 0);
  EXPECT_GT(r.wrong_object, 0);
  int timeouts = 0, wrong = 0;
  for (const auto& [text, s] : r.per_instruction) {
    EXPECT_EQ(s.successes + s.wrong_object + s.timeouts, s.episodes) << text;
    timeouts += s.timeouts;
    wrong += s.wrong_object;
    // "go forward": right or (turning right) wrong, never late; "turn right": right or (going
    // forward) late, never wrong; "turn left": never right.
    if (text == "go forward") {
      EXPECT_EQ(s.timeouts, 0);
    }
    if (text == "turn right") {
      EXPECT_EQ(s.wrong_object, 0);
    }
    if (text == "turn left") {
      EXPECT_EQ(s.successes, 0);
    }
  }
  EXPECT_EQ(timeouts, r.timeouts);
  EXPECT_EQ(wrong, r.wrong_object);
  const std::string json = r.to_json();
  EXPECT_NE(json.find("\"timeouts\": " + std::to_string(r.timeouts)), std::string::npos) << json;
  EXPECT_NE(json.find("\"wrong_object\": " + std::to_string(r.wrong_object)), std::string::npos) << json;
}

// One-step episodes over three objects A (x = 0), B (x = 50), C (x = 100); action k reaches slot
// k. The truth a finished step carries is the next episode's, as with the server's auto-reset.
class ThreeObjectEnvBatch : public EnvBatch {
 public:
  explicit ThreeObjectEnvBatch(size_t n) : results_(n) {}
  size_t size() const override { return results_.size(); }
  const std::vector<StepResult>& reset(uint64_t seed) override {
    rng_.seed(seed);
    for (auto& r : results_) new_episode(r);
    return results_;
  }
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    for (size_t e = 0; e < results_.size(); ++e) {
      const bool ok = actions[e] == results_[e].info.truth.correct_slot;
      new_episode(results_[e]);
      results_[e].terminated = true;
      results_[e].info.success = ok;
      results_[e].info.reached_slot = actions[e];
    }
    return results_;
  }

 private:
  void new_episode(StepResult& r) {
    r = StepResult{};
    r.info.truth.correct_slot = static_cast<int>(rng_() % 3);
    r.info.truth.objects = {{0, "A", 0, 0}, {1, "B", 50, 0}, {2, "C", 100, 0}};
    r.observation.instruction = std::string("go to ") + "ABC"[r.info.truth.correct_slot];
  }
  std::mt19937_64 rng_;
  std::vector<StepResult> results_;
};

TEST(Evaluate, CountsWhatTheWrongObjectEpisodesReached) {
  ThreeObjectEnvBatch envs(4);
  auto always_a = [](const std::vector<StepResult>&, std::vector<int>& a) { std::fill(a.begin(), a.end(), 0); };
  EvalResult r = run_episodes(envs, 400, 9, always_a);
  const int b = r.per_instruction["go to B"].episodes, c = r.per_instruction["go to C"].episodes;
  ASSERT_GT(b, 0);
  ASSERT_GT(c, 0);
  EXPECT_EQ(r.wrong_object, b + c);
  EXPECT_EQ(r.successes, r.per_instruction["go to A"].episodes);
  // A is one of B's two nearest neighbours (50 away, as C is) but not C's (B is, 50 against 100).
  EXPECT_EQ(r.wrong_nearest, b);
  // At random among the other two: B's both are nearest (1 each), C's one of two (0.5 each).
  EXPECT_DOUBLE_EQ(r.wrong_nearest_chance, b + 0.5 * c);
  const std::map<std::pair<std::string, std::string>, int> expected{{{"B", "A"}, b}, {{"C", "A"}, c}};
  EXPECT_EQ(r.confusions, expected);
  const std::string json = r.to_json();
  EXPECT_NE(json.find("\"wrong_nearest\": " + std::to_string(b)), std::string::npos) << json;
  EXPECT_NE(json.find("\"reached\": \"A\""), std::string::npos) << json;

  // The other neighbour of B counts as a near miss too.
  auto always_c = [](const std::vector<StepResult>&, std::vector<int>& a) { std::fill(a.begin(), a.end(), 2); };
  EvalResult rc = run_episodes(envs, 400, 9, always_c);
  EXPECT_EQ(rc.wrong_nearest, rc.per_instruction["go to B"].episodes);
  EXPECT_EQ(rc.wrong_object, rc.per_instruction["go to A"].episodes + rc.per_instruction["go to B"].episodes);
}

// The first-step guesses are scored per counted episode: right in all of them when each names the
// truth's slot, in the even envs' share when only those do, and among the failures as well.
TEST(Evaluate, ScoresTheFirstStepGuessOfEveryCountedEpisode) {
  testing::ScriptedEnvBatch envs(7, 8);
  envs.set_ground_truth();
  std::vector<int> guess(7, -1);
  bool only_even = false;
  auto choose = [&](const std::vector<StepResult>& obs, std::vector<int>& actions) {
    for (size_t e = 0; e < obs.size(); ++e) {
      actions[e] = 0;  // always "left": right in the "turn left" episodes only
      const int named = correct_slot_left_to_right(obs[e].info.truth);
      guess[e] = only_even && e % 2 ? (named + 1) % 3 : named;
    }
  };
  EvalResult all = run_episodes(envs, 500, 5, choose, {}, &guess);
  EXPECT_EQ(all.target_head_correct, 500);
  EXPECT_EQ(all.target_head_correct_in_failures, 500 - all.successes);
  EXPECT_GT(500 - all.successes, 0);
  only_even = true;
  EvalResult even = run_episodes(envs, 500, 5, choose, {}, &guess);
  EXPECT_EQ(even.target_head_correct, 72 + 72 + 71 + 71);  // envs 0, 2, 4, 6; the first three run 72
  EXPECT_LT(even.target_head_correct_in_failures, all.target_head_correct_in_failures);
  EXPECT_EQ(run_episodes(envs, 50, 5, choose).target_head_correct, -1);  // no guesses: not scored
  EXPECT_NE(all.to_json().find("\"first_step_correct\": 500"), std::string::npos) << all.to_json();
}

// greedy_policy writes the head's slot at an episode's first step and keeps it through the others.
TEST(Evaluate, GreedyPolicyKeepsTheHeadsFirstStepGuess) {
  torch::manual_seed(3);
  const Vocabulary vocab = Vocabulary::from_instructions(testing::ScriptedEnvBatch::instructions());
  PolicyConfig pc;
  pc.encoder = "conv";
  pc.vocab_size = vocab.size();
  pc.frame_height = pc.frame_width = 64;
  pc.hidden = 32;
  pc.gru_dim = 16;
  pc.target_slots = 3;
  auto net = make_policy(pc);
  testing::ScriptedEnvBatch envs(4, 64, /*episode_steps=*/3);
  envs.set_ground_truth();
  std::vector<int> guess;
  ActionChooser choose = greedy_policy(*net, vocab, nullptr, 4, &guess);
  ASSERT_EQ(guess, std::vector<int>(4, -1));
  std::vector<int> actions(4);
  const std::vector<StepResult>* obs = &envs.reset(1);
  choose(*obs, actions);
  const std::vector<int> first = guess;
  for (int g : first) EXPECT_TRUE(g >= 0 && g < 3) << g;
  // A fresh state on the same first frames names the same slots.
  InstructionTable table(&vocab);
  auto ids = torch::empty({4}, torch::kInt64);
  for (int64_t e = 0; e < 4; ++e) ids[e] = table.id((*obs)[e].observation.instruction);
  torch::NoGradGuard ng;
  const at::Tensor ins = net->embed_instructions(table.tokens(), table.lengths()).index_select(0, ids);
  const at::Tensor named = net->step(policy_features(*obs, nullptr), ins, torch::zeros({4}, torch::kInt64),
                                     net->initial_state(4))
                               .target_logits.argmax(1);
  for (int64_t e = 0; e < 4; ++e) EXPECT_EQ(first[e], named[e].item<int64_t>()) << e;
  obs = &envs.step(actions);  // step 1 of 3: no new guesses, so a planted value stays
  for (const StepResult& r : *obs) ASSERT_EQ(r.observation.step, 1);
  std::fill(guess.begin(), guess.end(), -7);
  choose(*obs, actions);
  EXPECT_EQ(guess, std::vector<int>(4, -7));
}

TEST(Evaluate, WilsonIntervalMatchesKnownValues) {
  double lo, hi;
  wilson_interval(50, 100, &lo, &hi);
  EXPECT_NEAR(lo, 0.4038, 1e-4);
  EXPECT_NEAR(hi, 0.5962, 1e-4);
  wilson_interval(500, 500, &lo, &hi);
  EXPECT_NEAR(lo, 0.99239, 1e-4);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  wilson_interval(0, 0, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
  // None and all of n: the open end is exactly 0 / 1 for every n, not a rounding away from it.
  for (int n : {1, 5, 6, 7, 500, 2000}) {
    wilson_interval(0, n, &lo, &hi);
    EXPECT_EQ(lo, 0.0) << n;
    EXPECT_GT(hi, 0.0) << n;
    wilson_interval(n, n, &lo, &hi);
    EXPECT_EQ(hi, 1.0) << n;
    EXPECT_LT(lo, 1.0) << n;
  }
}

TEST(Evaluate, RejectsZeroEpisodesAndNoEnvs) {
  testing::ScriptedEnvBatch envs(2, 8);
  auto choose = [](const std::vector<StepResult>&, std::vector<int>& a) { std::fill(a.begin(), a.end(), 0); };
  EXPECT_THROW(run_episodes(envs, 0, 1, choose), std::invalid_argument);
  testing::ScriptedEnvBatch none(0, 8);  // the quota would divide by 0
  EXPECT_THROW(run_episodes(none, 10, 1, choose), std::invalid_argument);
}

}  // namespace
}  // namespace langground::trainer
