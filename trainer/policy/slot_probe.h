// A supervised probe of a frozen representation. The latent policy's own network (gated attention,
// Linear 256, LSTM cell, its head sized to the object slots) learns by cross-entropy which object,
// counted left to right in the view, the instruction names, from an episode's first frame. On Easy
// the first frame shows every object, so a policy that knows where to go must be able to name the
// slot: the probe's held-out accuracy next to the A3C policy's says whether the representation or
// the reinforcement learning is what falls short. The same probe on the A3C-GA conv network
// (for_frames) learns end to end from the pixels: whether that network can ground by supervision.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ATen/core/Tensor.h>

namespace langground::trainer {

struct ProbeSet {
  // [N, latent_dim] float, the frozen encoder's output per first frame; for the conv network the
  // frames themselves, [N, 3, H, W] uint8 (scaled to [0, 1] as they are used, as in A3C).
  at::Tensor features;
  at::Tensor instruction;  // [N] int64, rows of the instruction token table
  at::Tensor label;        // [N] int64, the target's slot counted left to right
  std::vector<std::string> target_class;  // [N], for the per-class breakdown
  int64_t size() const { return features.defined() ? features.size(0) : 0; }
};

struct ProbeOptions {
  int64_t epochs = 40, batch = 256;
  double lr = 1e-3;
  uint64_t seed = 0;
};

struct ProbeScore {
  int64_t correct = 0, total = 0;
  std::map<std::string, std::pair<int64_t, int64_t>> per_class;  // target class -> (correct, total)
  double accuracy() const { return total ? static_cast<double>(correct) / total : 0.0; }
};

// How much of a latent the encoder uses, by the usual active-units rule: a dimension whose
// posterior mean varies across frames by a std of at most min_std (0.1 against a unit prior) is
// inactive, near-constant and most likely collapsed to the prior. Read next to the probe's accuracy.
struct LatentSpread {
  double min_std = 0;                      // the threshold the counts use
  int64_t dims = 0, active = 0;            // all dimensions; those with std > min_std
  double min_active_std = 0, max_std = 0;  // the smallest over the active ones (0 if none); the largest of all
};
inline constexpr double kActiveLatentStd = 0.1;
// features: [N, D] float with N >= 2 and D >= 1.
LatentSpread latent_spread(const at::Tensor& features, double min_std = kActiveLatentStd);

class SlotProbe {
 public:
  // tokens [K, L] / lengths [K]: the instruction table the sets' rows index; slots: objects per
  // layout (the head's size). Weights are initialised from `seed`.
  SlotProbe(at::Tensor tokens, at::Tensor lengths, int64_t vocab_size, int64_t latent_dim, int64_t slots,
            uint64_t seed);
  // The A3C-GA conv network on frames of frame_width x frame_height, trained end to end.
  static SlotProbe for_frames(at::Tensor tokens, at::Tensor lengths, int64_t vocab_size, int64_t frame_height,
                              int64_t frame_width, int64_t slots, uint64_t seed);
  SlotProbe(SlotProbe&&) noexcept;
  ~SlotProbe();
  // Minibatch Adam over `data`; returns each epoch's mean loss. Throws std::invalid_argument for
  // sets whose shapes disagree or whose labels fall outside the slots.
  std::vector<double> fit(const ProbeSet& data, const ProbeOptions& options);
  ProbeScore score(const ProbeSet& data) const;

 private:
  struct Impl;
  explicit SlotProbe(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace langground::trainer
