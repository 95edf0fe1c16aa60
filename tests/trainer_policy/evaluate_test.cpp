#include <gtest/gtest.h>

#include "scripted_env.h"
#include "trainer/policy/evaluate.h"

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
}

TEST(Evaluate, RejectsZeroEpisodes) {
  testing::ScriptedEnvBatch envs(2, 8);
  auto choose = [](const std::vector<StepResult>&, std::vector<int>& a) { std::fill(a.begin(), a.end(), 0); };
  EXPECT_THROW(run_episodes(envs, 0, 1, choose), std::invalid_argument);
}

}  // namespace
}  // namespace langground::trainer
