// Turning SDK step results into model inputs: frames as tensors, instructions as rows of a table
// whose token matrix the policy's GRU embeds once per rollout.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "langground/types.h"
#include "trainer/policy/vocabulary.h"

namespace langground::trainer {

class Encoder;

// Instruction text -> row id; rows are added on first sight (words must be in the vocabulary).
class InstructionTable {
 public:
  explicit InstructionTable(const Vocabulary* vocab) : vocab_(vocab) {}
  int64_t id(const std::string& text);
  int64_t size() const { return static_cast<int64_t>(texts_.size()); }
  const std::string& text(int64_t id) const { return texts_[id]; }
  // [K, L] int64 padded with 0 and [K] lengths, for every row so far.
  at::Tensor tokens() const;
  at::Tensor lengths() const;

 private:
  const Vocabulary* vocab_;
  std::map<std::string, int64_t> ids_;
  std::vector<std::string> texts_;
  std::vector<std::vector<int64_t>> tokens_;
};

// uint8 [B, 3, H, W] from the batch's RGB (HWC) frames; all frames must share one size.
at::Tensor frames_to_tensor(const std::vector<StepResult>& batch);

// uint8 frames -> float in [0, 1], the scale the conv network sees them at (strides kept).
at::Tensor scaled_frames(const at::Tensor& frames);

// What the policy consumes for the batch: the frozen encoder's latent means (draw / vae) or the
// frames scaled to [0, 1] (conv: float [B, 3, H, W] stored channels-last). `encoder` may be null
// for conv.
at::Tensor policy_features(const std::vector<StepResult>& batch, const Encoder* encoder);

// int64 [B]: where each result's correct object stands left to right among its layout's objects
// as the agent faces them (correct_slot_left_to_right), the target head's labels. Throws
// std::runtime_error naming the env when its ground truth does not hold `slots` objects.
at::Tensor target_slot_labels(const std::vector<StepResult>& batch, int64_t slots);

}  // namespace langground::trainer
