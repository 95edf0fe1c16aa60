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

at::Tensor target_head_loss(const at::Tensor& target_nll, double coef) {
  TORCH_CHECK(target_nll.dim() == 2, "target_head_loss: expected [T, E], got ", target_nll.sizes());
  return coef * target_nll.sum() / static_cast<double>(target_nll.size(1));
}

void RolloutTerms::add_target(const at::Tensor& logits, const at::Tensor& labels) {
  TORCH_CHECK(logits.defined(), "RolloutTerms::add_target: the policy has no target head (target_slots = 0)");
  TORCH_CHECK(logits.dim() == 2 && labels.dim() == 1 && labels.size(0) == logits.size(0),
              "RolloutTerms::add_target: expected logits [E, S], labels [E], got logits ", logits.sizes(), ", labels ",
              labels.sizes());
  TORCH_CHECK(labels.numel() == 0 || (labels.min().item<int64_t>() >= 0 && labels.max().item<int64_t>() < logits.size(1)),
              "RolloutTerms::add_target: labels outside [0, ", logits.size(1), ")");
  target_nll_.push_back(-torch::log_softmax(logits, 1).gather(1, labels.unsqueeze(1)).squeeze(1));
  target_correct_ += logits.detach().argmax(1).eq(labels).sum().item<int64_t>();
}

RolloutTerms::Stacked RolloutTerms::stack() const {
  TORCH_CHECK(!values_.empty(), "RolloutTerms::stack: no steps recorded");
  TORCH_CHECK(target_nll_.empty() || target_nll_.size() == values_.size(), "RolloutTerms::stack: ",
              target_nll_.size(), " target terms for ", values_.size(), " steps");
  return {torch::stack(logp_taken_), torch::stack(entropy_), torch::stack(values_),
          target_nll_.empty() ? at::Tensor() : torch::stack(target_nll_), target_correct_};
}

}  // namespace langground::trainer
