// The grounding policies: an instruction encoder (word embedding -> GRU) fused with the frame
// representation by gated attention, then an LSTM cell with actor and critic heads.
//   draw / vae: frozen latent (500 = 10 x 50 means) * sigmoid(Linear(GRU)) -> Linear 256 -> LSTM 256
//   conv (A3C-GA): conv stack on 3x168x300 -> 64x8x17, per-channel gate sigmoid(Linear 256->64),
//                  Linear 8704 -> 256 -> LSTMCell 256, time-step embedding 32 -> heads on 288
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>

namespace langground::trainer {

struct PolicyConfig {
  std::string encoder = "draw";  // draw | vae | conv
  int64_t vocab_size = 0;        // incl. padding id 0
  int64_t latent_dim = 500;      // draw / vae input
  int64_t frame_height = 168, frame_width = 300;  // conv input
  int64_t hidden = 256;
  int64_t word_dim = 32;
  int64_t gru_dim = 256;
  int64_t max_steps = 30;  // time embedding has max_steps + 1 rows
  int64_t num_actions = 3;
  // conv only: "fp32", or "bf16" (conv layers in bfloat16 through oneDNN, weights kept in float32;
  // ~1.7x the fp32 rate on CPUs with AVX512-BF16, the rest of the network stays float32).
  std::string conv_precision = "fp32";
  // Object slots of the auxiliary target head (0: none). With it the network also names, from its
  // recurrent state, where the instruction's object stands left to right among the layout's
  // objects: a supervised signal (A3CConfig::target_coef) that eval and the policy do not use.
  int64_t target_slots = 0;

  bool uses_latent() const { return encoder != "conv"; }
  std::string to_json() const;
  static PolicyConfig from_json(const std::string& text);
  void validate() const;  // throws std::invalid_argument naming the field and value
};

struct RecurrentState {
  at::Tensor h, c;  // [batch, hidden]
};

struct PolicyStep {
  at::Tensor logits;  // [batch, num_actions]
  at::Tensor value;   // [batch]
  RecurrentState next;
  at::Tensor target_logits;  // [batch, target_slots]; undefined when the config has no target head
};

class PolicyNet : public torch::nn::Module {
 public:
  explicit PolicyNet(const PolicyConfig& config) : config_(config) {}
  // tokens: [K, L] int64 padded with 0, lengths: [K] int64 -> [K, gru_dim].
  virtual at::Tensor embed_instructions(const at::Tensor& tokens, const at::Tensor& lengths) = 0;
  // features: [B, latent_dim] (draw/vae) or [B, 3, H, W] in [0, 1] (conv); instruction: [B, gru_dim];
  // time_index: [B] int64 step within the episode.
  virtual PolicyStep step(const at::Tensor& features, const at::Tensor& instruction,
                          const at::Tensor& time_index, const RecurrentState& state) = 0;
  // Training rollouts: a policy whose big layers form their weight gradients once per rollout
  // (StepLinear) needs the rollout's shape before its first grad-mode step and finish_backward()
  // after loss.backward(); without begin_rollout(), step() is plain autograd.
  virtual void begin_rollout(int64_t /*steps*/, int64_t /*batch*/) {}
  virtual void finish_backward() {}
  RecurrentState initial_state(int64_t batch) const;
  const PolicyConfig& config() const { return config_; }

 protected:
  PolicyConfig config_;
};

std::shared_ptr<PolicyNet> make_policy(const PolicyConfig& config);

// Copies every parameter of `from` into `to` (same architecture). Buffers are not copied: neither
// policy has any (a batch norm's running statistics would need copying too).
void copy_parameters(PolicyNet& to, const PolicyNet& from);

// Copies the parameters `from` has into `to`, by name, for a `to` that adds a target head to
// `from`'s architecture (the head keeps its initial weights). Throws std::logic_error on a
// parameter of `from` that `to` lacks or holds in another shape.
void copy_shared_parameters(PolicyNet& to, const PolicyNet& from);

}  // namespace langground::trainer
