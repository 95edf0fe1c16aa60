// The actor-critic loss of one rollout: A3C's policy gradient, or PPO's clipped surrogate when the
// rollout is learned from again after the policy has moved (A3CConfig::rollout_epochs > 1).
#pragma once

#include <ATen/core/Tensor.h>

#include <vector>

namespace langground::trainer {

struct ActorCriticWeights {
  double entropy = 0.01;  // bonus per nat of policy entropy
  double value = 0.5;     // weight of the value loss 0.5 * (R - V)^2
  double ratio_clip = 0.2;  // PPO's epsilon: the ratio pi / pi_old is clipped to [1 - e, 1 + e]
};

// All tensors [T, E] (rollout steps x envs). logp_taken, entropy and values carry gradients;
// advantages and returns are constants. Without old_logp (undefined) the policy term is A3C's
// -sum(logp * A); with it, PPO's -sum(min(r A, clip(r, 1 - e, 1 + e) A)), r = exp(logp - old_logp),
// whose gradient equals A3C's while r = 1. Summed over the rollout and divided by E, as the
// reference A3C sums over its steps per env.
at::Tensor actor_critic_loss(const at::Tensor& logp_taken, const at::Tensor& old_logp, const at::Tensor& entropy,
                             const at::Tensor& values, const at::Tensor& advantages, const at::Tensor& returns,
                             const ActorCriticWeights& weights);

// The target head's supervised loss: coef * its negative log-likelihood of the labels, summed over
// the rollout [T, E] and divided by E as the actor-critic terms are.
at::Tensor target_head_loss(const at::Tensor& target_nll, double coef);

// The per-step terms of one rollout's loss, gathered as its forward pass runs. A3C's pass (which
// samples the actions) and each replay (which takes them from the rollout) both record here, so
// the two passes compute their terms the same way.
class RolloutTerms {
 public:
  // logp: the step's log-probabilities [E, A]; actions: the actions taken [E, 1] (int64);
  // value: the critic's values [E].
  void add(const at::Tensor& logp, const at::Tensor& actions, const at::Tensor& value);
  // The target head's logits [E, S] against the step's labels [E] (int64); every step or none.
  void add_target(const at::Tensor& logits, const at::Tensor& labels);

  struct Stacked {
    at::Tensor logp_taken, entropy, values;  // [T, E], with the graph to the policy's weights
    at::Tensor target_nll;                   // [T, E] likewise; undefined without add_target
    int64_t target_correct = 0;              // steps whose most likely slot was the label
  };
  Stacked stack() const;

 private:
  std::vector<at::Tensor> logp_taken_, entropy_, values_;  // one [E] tensor per step
  std::vector<at::Tensor> target_nll_;
  int64_t target_correct_ = 0;
};

}  // namespace langground::trainer
