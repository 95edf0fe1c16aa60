#include <gtest/gtest.h>

#include <cmath>
#include <torch/torch.h>

#include "trainer/policy/actor_critic_loss.h"

namespace langground::trainer {
namespace {

// One rollout step for two envs: logp, entropy and value with gradients, fixed A and R.
struct Rollout {
  at::Tensor logp = torch::tensor({{std::log(0.5f), std::log(0.25f)}}).requires_grad_(true);
  at::Tensor entropy = torch::tensor({{1.0f, 0.5f}}).requires_grad_(true);
  at::Tensor values = torch::tensor({{0.2f, -0.1f}}).requires_grad_(true);
  at::Tensor advantages = torch::tensor({{2.0f, -1.0f}});
  at::Tensor returns = torch::tensor({{1.2f, 0.3f}});
};

TEST(ActorCriticLoss, A3CTermsMatchHandComputedValues) {
  Rollout r;
  const ActorCriticWeights w{0.01, 0.5, 0.2};
  at::Tensor loss = actor_critic_loss(r.logp, at::Tensor(), r.entropy, r.values, r.advantages, r.returns, w);
  // policy -(ln 0.5 * 2 + ln 0.25 * -1) = 2 ln 2 - 2 ln 2 = 0; entropy -0.01 * 1.5;
  // value 0.5 * 0.5 * (1.0^2 + 0.4^2) = 0.29; / 2 envs.
  EXPECT_NEAR(loss.item<double>(), (0.0 - 0.015 + 0.29) / 2, 1e-6);
  loss.backward();
  EXPECT_NEAR(r.logp.grad()[0][0].item<double>(), -2.0 / 2, 1e-6);
  EXPECT_NEAR(r.logp.grad()[0][1].item<double>(), 1.0 / 2, 1e-6);
  EXPECT_NEAR(r.values.grad()[0][0].item<double>(), 0.5 * -(1.2 - 0.2) / 2, 1e-6);
  EXPECT_NEAR(r.entropy.grad()[0][1].item<double>(), -0.01 / 2, 1e-6);
}

TEST(ActorCriticLoss, ClippedRatioEqualsA3CAtTheSamplingPolicy) {
  Rollout a, b;
  const ActorCriticWeights w;
  actor_critic_loss(a.logp, at::Tensor(), a.entropy, a.values, a.advantages, a.returns, w).backward();
  actor_critic_loss(b.logp, b.logp.detach(), b.entropy, b.values, b.advantages, b.returns, w).backward();
  EXPECT_TRUE(torch::allclose(a.logp.grad(), b.logp.grad()));
  EXPECT_TRUE(torch::allclose(a.values.grad(), b.values.grad()));
}

TEST(ActorCriticLoss, ClipStopsThePolicyGradientPastTheTrustRegion) {
  Rollout r;
  const ActorCriticWeights w{0.0, 0.5, 0.2};
  // Env 0 (A = 2): the action became 1.5x as likely, past 1.2: clipped, no gradient, term -1.2 * 2.
  // Env 1 (A = -1): 0.9x, inside [0.8, 1.2]: unclipped, term -(0.9 * -1) with gradient 0.9.
  const at::Tensor old_logp = r.logp.detach() - torch::tensor({{1.5f, 0.9f}}).log();
  at::Tensor loss = actor_critic_loss(r.logp, old_logp, r.entropy, r.values, r.advantages, r.returns, w);
  EXPECT_NEAR(loss.item<double>(), (-1.2 * 2 + 0.9 + 0.29) / 2, 1e-5);
  loss.backward();
  EXPECT_EQ(r.logp.grad()[0][0].item<double>(), 0.0);
  EXPECT_NEAR(r.logp.grad()[0][1].item<double>(), 0.9 / 2, 1e-5);
}

TEST(ActorCriticLoss, TargetHeadTermsMatchHandComputedValues) {
  // Two steps of two envs over three slots, labels 0 and 1; the probabilities by hand.
  RolloutTerms terms;
  const at::Tensor step0 = torch::tensor({{1.0f, 0.0f, 0.0f}, {2.0f, 0.0f, 0.0f}}).requires_grad_(true);
  const at::Tensor step1 = torch::tensor({{0.0f, std::log(3.0f), 0.0f}, {0.0f, 1.0f, 0.0f}}).requires_grad_(true);
  for (const at::Tensor& logits : {step0, step1}) {
    terms.add(torch::log_softmax(torch::zeros({2, 3}), 1), torch::zeros({2, 1}, torch::kInt64), torch::zeros({2}));
    terms.add_target(logits, torch::tensor({0, 1}, torch::kInt64));
  }
  const RolloutTerms::Stacked t = terms.stack();
  ASSERT_EQ(t.target_nll.sizes(), (std::vector<int64_t>{2, 2}));
  const double e = std::exp(1.0), e2 = std::exp(2.0);
  EXPECT_NEAR(t.target_nll[0][0].item<double>(), std::log(e + 2) - 1, 1e-6);  // right, at e / (e + 2)
  EXPECT_NEAR(t.target_nll[0][1].item<double>(), std::log(e2 + 2), 1e-5);     // wrong: slot 0 leads
  EXPECT_NEAR(t.target_nll[1][0].item<double>(), std::log(5.0), 1e-6);        // wrong: 1 of 1 + 3 + 1
  EXPECT_NEAR(t.target_nll[1][1].item<double>(), std::log(e + 2) - 1, 1e-6);  // right
  EXPECT_EQ(t.target_correct, 2);
  const at::Tensor loss = target_head_loss(t.target_nll, 0.5);
  EXPECT_NEAR(loss.item<double>(), 0.5 * (2 * (std::log(e + 2) - 1) + std::log(e2 + 2) + std::log(5.0)) / 2, 1e-5);
  loss.backward();
  // d/dlogit of -log softmax is p - onehot, times 0.5 / 2 envs.
  EXPECT_NEAR(step0.grad()[0][0].item<double>(), 0.25 * (e / (e + 2) - 1), 1e-6);
  EXPECT_NEAR(step0.grad()[1][0].item<double>(), 0.25 * (e2 / (e2 + 2)), 1e-6);
}

TEST(ActorCriticLoss, TargetLabelsOutsideTheHeadOrNoHeadAreRefused) {
  RolloutTerms terms;
  try {
    terms.add_target(torch::zeros({2, 3}), torch::tensor({0, 3}, torch::kInt64));
    FAIL() << "label 3 of a 3-slot head was accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("labels outside [0, 3)"), std::string::npos) << e.what();
  }
  try {
    terms.add_target(at::Tensor(), torch::tensor({0, 1}, torch::kInt64));
    FAIL() << "a target loss without a head was accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no target head"), std::string::npos) << e.what();
  }
}

TEST(ActorCriticLoss, MismatchedShapesNameThem) {
  Rollout r;
  try {
    actor_critic_loss(r.logp, at::Tensor(), r.entropy, r.values, torch::zeros({2, 2}), r.returns, {});
    FAIL() << "a [2, 2] advantage against [1, 2] log-probabilities was accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("advantages [2, 2]"), std::string::npos) << e.what();
  }
}

TEST(RolloutTerms, RecordsEntropyTakenLogProbabilityAndValuePerStep) {
  RolloutTerms terms;
  // Two steps of two envs over three actions; env 1 of step 0 is uniform.
  const at::Tensor p0 = torch::tensor({{0.5f, 0.25f, 0.25f}, {1 / 3.0f, 1 / 3.0f, 1 / 3.0f}});
  const at::Tensor p1 = torch::tensor({{0.1f, 0.2f, 0.7f}, {0.6f, 0.3f, 0.1f}});
  terms.add(p0.log(), torch::tensor({{0}, {2}}, torch::kInt64), torch::tensor({0.4f, -0.2f}));
  terms.add(p1.log(), torch::tensor({{2}, {1}}, torch::kInt64), torch::tensor({0.1f, 0.3f}));
  const RolloutTerms::Stacked t = terms.stack();
  ASSERT_EQ(t.logp_taken.sizes(), (std::vector<int64_t>{2, 2}));
  EXPECT_NEAR(t.logp_taken[0][0].item<double>(), std::log(0.5), 1e-6);
  EXPECT_NEAR(t.logp_taken[0][1].item<double>(), std::log(1 / 3.0), 1e-6);
  EXPECT_NEAR(t.logp_taken[1][0].item<double>(), std::log(0.7), 1e-6);
  EXPECT_NEAR(t.logp_taken[1][1].item<double>(), std::log(0.3), 1e-6);
  EXPECT_NEAR(t.entropy[0][0].item<double>(), -(0.5 * std::log(0.5) + 0.5 * std::log(0.25)), 1e-6);
  EXPECT_NEAR(t.entropy[0][1].item<double>(), std::log(3.0), 1e-6);
  EXPECT_NEAR(t.values[1][1].item<double>(), 0.3, 1e-6);
}

TEST(RolloutTerms, BadShapesAndEmptyRolloutsNameTheProblem) {
  RolloutTerms terms;
  try {
    terms.add(torch::zeros({2, 3}), torch::zeros({2}, torch::kInt64), torch::zeros({2}));
    FAIL() << "actions without their [E, 1] column were accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("actions [2]"), std::string::npos) << e.what();
  }
  try {
    terms.stack();
    FAIL() << "an empty rollout was stacked";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no steps recorded"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace langground::trainer
