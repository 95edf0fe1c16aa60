// A policy's checkpoint (DIR/policy.pt): one LibTorch archive with the weights, the optimizer's
// state, the run's counters, the vocabulary and the encoder checkpoint's path, so evaluation and
// resumption need nothing else. Written atomically (a crash leaves the previous one whole).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trainer/policy/policy_net.h"
#include "trainer/policy/vocabulary.h"

namespace torch::optim {
class Optimizer;
}
namespace torch::serialize {
class InputArchive;
}

namespace langground::trainer {

struct TrainCounters {
  int64_t env_steps = 0;
  int64_t updates = 0;  // rollouts learned from (a rollout's replays are not counted again)
  int64_t episodes = 0;
  int64_t successes = 0;
  double wall_seconds = 0;  // accumulated over resumed runs
};

struct PolicyBundle {
  std::shared_ptr<PolicyNet> net;
  Vocabulary vocab;
  std::string encoder_checkpoint;  // draw / vae
  TrainCounters counters;
};

// Throws std::runtime_error naming the path for a missing or damaged file.
PolicyBundle load_policy_checkpoint(const std::string& path);

// Warm start: copies the weights of the policy in `path` into `bundle` (counters and optimizer
// stay fresh), e.g. to carry a trained policy over to a further-trained encoder of the same
// shape. Returns the env steps that policy had trained for. A policy without a target head may
// start one that has it (the head keeps its initial weights). Throws std::invalid_argument naming
// both sides when its architecture or vocabulary differs from `bundle`'s otherwise.
int64_t warm_start_policy(PolicyBundle& bundle, const std::string& path);

// The trainer's side. `optimizer` may be null (nothing to resume it from); `worker_updates` are
// the per-worker update counts that place each worker in its reseeding schedule.
void save_training_checkpoint(const std::string& path, const PolicyBundle& bundle,
                              const torch::optim::Optimizer* optimizer, const std::string& optimizer_kind,
                              const std::vector<int64_t>& worker_updates);

struct TrainingCheckpoint {
  TrainingCheckpoint();
  ~TrainingCheckpoint();
  TrainingCheckpoint(TrainingCheckpoint&&) noexcept;
  PolicyBundle bundle;
  std::string optimizer_kind;  // empty when it was saved without an optimizer
  std::vector<int64_t> worker_updates;
  // file_fingerprint of the bytes the weights were read from: one read serves both, so a file
  // replaced meanwhile (a run still training there) cannot pair one checkpoint's weights with
  // another's fingerprint.
  std::string fingerprint;
  // Loads the saved optimizer state into `optimizer` if it was saved by an optimizer of `kind`;
  // returns whether it did.
  bool restore_optimizer(torch::optim::Optimizer& optimizer, const std::string& kind) const;

 private:
  friend TrainingCheckpoint load_training_checkpoint(const std::string& path);
  std::unique_ptr<torch::serialize::InputArchive> archive_;
};

// Throws std::runtime_error naming the path for a missing or damaged file.
TrainingCheckpoint load_training_checkpoint(const std::string& path);

}  // namespace langground::trainer
