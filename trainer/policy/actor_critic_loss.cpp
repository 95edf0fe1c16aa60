#include "trainer/policy/actor_critic_loss.h"

#include <torch/torch.h>

namespace langground::trainer {

at::Tensor actor_critic_loss(const at::Tensor& logp_taken, const at::Tensor& old_logp, const at::Tensor& entropy,
                             const at::Tensor& values, const at::Tensor& advantages, const at::Tensor& returns,
                             const ActorCriticWeights& w) {
  TORCH_CHECK(logp_taken.dim() == 2 && logp_taken.sizes() == advantages.sizes() &&
                  logp_taken.sizes() == values.sizes() && logp_taken.sizes() == returns.sizes() &&
                  logp_taken.sizes() == entropy.sizes(),
              "actor_critic_loss: expected [T, E] tensors of one shape, got logp ", logp_taken.sizes(), ", entropy ",
              entropy.sizes(), ", values ", values.sizes(), ", advantages ", advantages.sizes(), ", returns ",
              returns.sizes());
  at::Tensor policy;
  if (!old_logp.defined()) {
    policy = -(logp_taken * advantages).sum();
  } else {
    TORCH_CHECK(old_logp.sizes() == logp_taken.sizes(), "actor_critic_loss: old_logp ", old_logp.sizes(),
                " is not the shape of logp ", logp_taken.sizes());
    const at::Tensor ratio = (logp_taken - old_logp).exp();
    const at::Tensor clipped = ratio.clamp(1.0 - w.ratio_clip, 1.0 + w.ratio_clip);
    policy = -torch::min(ratio * advantages, clipped * advantages).sum();
  }
  const at::Tensor value_loss = 0.5 * (returns - values).pow(2).sum();
  return (policy - w.entropy * entropy.sum() + w.value * value_loss) / static_cast<double>(logp_taken.size(1));
}

void RolloutTerms::add(const at::Tensor& logp, const at::Tensor& actions, const at::Tensor& value) {
  TORCH_CHECK(logp.dim() == 2 && actions.dim() == 2 && actions.size(1) == 1 && actions.size(0) == logp.size(0) &&
                  value.dim() == 1 && value.size(0) == logp.size(0),
              "RolloutTerms::add: expected logp [E, A], actions [E, 1], value [E], got logp ", logp.sizes(),
              ", actions ", actions.sizes(), ", value ", value.sizes());
  entropy_.push_back(-(logp.exp() * logp).sum(1));
  logp_taken_.push_back(logp.gather(1, actions).squeeze(1));
  values_.push_back(value);
}

RolloutTerms::Stacked RolloutTerms::stack() const {
  TORCH_CHECK(!values_.empty(), "RolloutTerms::stack: no steps recorded");
  return {torch::stack(logp_taken_), torch::stack(entropy_), torch::stack(values_)};
}

}  // namespace langground::trainer
