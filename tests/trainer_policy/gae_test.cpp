#include <gtest/gtest.h>

#include "trainer/policy/gae.h"

namespace langground::trainer {
namespace {

TEST(Gae, EpisodeEndingInTheRolloutIgnoresTheBootstrap) {
  const float r[] = {0, 0, 1}, v[] = {0.5f, 0.6f, 0.7f};
  const uint8_t d[] = {0, 0, 1};
  float ret[3], adv[3];
  compute_gae(r, v, d, 3, 1, /*bootstrap=*/9.0f, 0.9f, 0.5f, ret, adv);
  EXPECT_NEAR(ret[2], 1.0, 1e-6);
  EXPECT_NEAR(ret[1], 0.9, 1e-6);
  EXPECT_NEAR(ret[0], 0.81, 1e-6);
  EXPECT_NEAR(adv[2], 0.3, 1e-6);
  EXPECT_NEAR(adv[1], 0.165, 1e-6);
  EXPECT_NEAR(adv[0], 0.11425, 1e-6);
}

TEST(Gae, TauOneGivesReturnsMinusValues) {
  const float r[] = {1, 0}, v[] = {0.5f, 0.4f};
  const uint8_t d[] = {0, 0};
  float ret[2], adv[2];
  compute_gae(r, v, d, 2, 1, 2.0f, 0.9f, 1.0f, ret, adv);
  EXPECT_NEAR(ret[1], 1.8, 1e-6);
  EXPECT_NEAR(ret[0], 2.62, 1e-6);
  EXPECT_NEAR(adv[1], 1.4, 1e-6);
  EXPECT_NEAR(adv[0], 2.12, 1e-6);
  EXPECT_NEAR(adv[0], ret[0] - v[0], 1e-6);
}

TEST(Gae, DoneInTheMiddleSplitsTheRolloutAndStrideWalksColumns) {
  // Two envs interleaved as a [steps=2, envs=2] block; env 0 is the interesting one.
  const float r[] = {1, 7, 0.5f, 7}, v[] = {0.2f, 7, 0.3f, 7};
  const uint8_t d[] = {1, 0, 0, 0};
  float ret[4] = {}, adv[4] = {};
  compute_gae(r, v, d, 2, 2, 1.0f, 0.5f, 1.0f, ret, adv);
  EXPECT_NEAR(ret[2], 1.0, 1e-6);
  EXPECT_NEAR(adv[2], 0.7, 1e-6);
  EXPECT_NEAR(ret[0], 1.0, 1e-6);  // the episode ended at step 0: nothing from step 1 flows back
  EXPECT_NEAR(adv[0], 0.8, 1e-6);
  EXPECT_EQ(ret[1], 0.0f);  // env 1's cells untouched
}

}  // namespace
}  // namespace langground::trainer
