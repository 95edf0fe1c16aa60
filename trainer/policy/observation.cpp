#include "trainer/policy/observation.h"

#include <stdexcept>
#include <torch/torch.h>

#include "trainer/encoder.h"
#include "trainer/policy/scripted_agent.h"

namespace langground::trainer {

int64_t InstructionTable::id(const std::string& text) {
  auto it = ids_.find(text);
  if (it != ids_.end()) return it->second;
  tokens_.push_back(vocab_->encode(text));  // throws for unknown words
  texts_.push_back(text);
  const int64_t id = static_cast<int64_t>(texts_.size()) - 1;
  ids_[text] = id;
  return id;
}

at::Tensor InstructionTable::tokens() const {
  size_t longest = 1;
  for (const auto& t : tokens_) longest = std::max(longest, t.size());
  auto out = torch::zeros({size(), static_cast<int64_t>(longest)}, torch::kInt64);
  auto acc = out.accessor<int64_t, 2>();
  for (size_t k = 0; k < tokens_.size(); ++k)
    for (size_t i = 0; i < tokens_[k].size(); ++i) acc[k][i] = tokens_[k][i];
  return out;
}

at::Tensor InstructionTable::lengths() const {
  auto out = torch::empty({size()}, torch::kInt64);
  for (size_t k = 0; k < tokens_.size(); ++k) out[k] = static_cast<int64_t>(tokens_[k].size());
  return out;
}

namespace {

// uint8 [B, H, W, 3]: the frames as they arrive (RGB, HWC).
at::Tensor frames_hwc(const std::vector<StepResult>& batch) {
  if (batch.empty()) throw std::invalid_argument("frames_to_tensor: empty batch");
  const int w = batch[0].observation.width, h = batch[0].observation.height;
  auto hwc = torch::empty({static_cast<int64_t>(batch.size()), h, w, 3}, torch::kUInt8);
  uint8_t* dst = hwc.data_ptr<uint8_t>();
  const size_t frame_bytes = static_cast<size_t>(w) * h * 3;
  for (size_t i = 0; i < batch.size(); ++i) {
    const Observation& o = batch[i].observation;
    if (o.width != w || o.height != h || o.rgb.size() != frame_bytes)
      throw std::invalid_argument("frames_to_tensor: frame " + std::to_string(i) + " is " +
                                  std::to_string(o.width) + "x" + std::to_string(o.height) +
                                  ", expected " + std::to_string(w) + "x" + std::to_string(h));
    std::memcpy(dst + i * frame_bytes, o.rgb.data(), frame_bytes);
  }
  return hwc;
}

}  // namespace

at::Tensor frames_to_tensor(const std::vector<StepResult>& batch) {
  return frames_hwc(batch).permute({0, 3, 1, 2}).contiguous();
}

at::Tensor scaled_frames(const at::Tensor& frames) { return frames.to(torch::kFloat32).div_(255.0); }

at::Tensor policy_features(const std::vector<StepResult>& batch, const Encoder* encoder) {
  torch::NoGradGuard no_grad;
  // The encoder runs in inference mode; its output is copied into an ordinary tensor so that the
  // policy's autograd graph may save it.
  if (encoder) return encoder->encode(frames_to_tensor(batch)).clone();
  // HWC is NCHW stored channels-last; `to` keeps those strides, so no transpose is made here (the
  // bf16 conv layers take channels-last as it is).
  return scaled_frames(frames_hwc(batch).permute({0, 3, 1, 2}));
}

at::Tensor target_slot_labels(const std::vector<StepResult>& batch, int64_t slots) {
  auto labels = torch::empty({static_cast<int64_t>(batch.size())}, torch::kInt64);
  auto acc = labels.accessor<int64_t, 1>();
  for (size_t e = 0; e < batch.size(); ++e) {
    const GroundTruth& t = batch[e].info.truth;
    if (static_cast<int64_t>(t.objects.size()) != slots)
      throw std::runtime_error("target head: env " + std::to_string(e) + "'s ground truth holds " +
                               std::to_string(t.objects.size()) + " objects where the head names " +
                               std::to_string(slots) + " slots (a scenario of another layout size?)");
    acc[e] = correct_slot_left_to_right(t);
  }
  return labels;
}

}  // namespace langground::trainer
