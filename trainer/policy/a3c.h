// Asynchronous advantage actor-critic (A3C) with GAE: worker threads, each with its own batch of
// envs and its own copy of the model, run n-step rollouts and apply their gradients to the shared
// model under a lock (lock-free Adam steps corrupt its moments: see the trainer notes).
#pragma once

#include <functional>
#include <memory>

#include "trainer/policy/a3c_config.h"
#include "trainer/policy/env_batch.h"
#include "trainer/policy/policy_checkpoint.h"

namespace langground::trainer {

class Encoder;

using EnvBatchFactory = std::function<std::unique_ptr<EnvBatch>(int worker)>;

class A3CTrainer {
 public:
  // `encoder` is required for draw / vae policies and ignored for conv.
  A3CTrainer(const A3CConfig& config, PolicyBundle bundle, std::shared_ptr<const Encoder> encoder);
  ~A3CTrainer();
  // Trains until config.total_steps env steps (or config.interrupt). With an out_dir it writes
  // DIR/policy.pt (policy_checkpoint.h) at segment boundaries and at the end, DIR/train_log.csv
  // and DIR/config.json, and resumes from DIR/policy.pt when it exists.
  TrainCounters train(const EnvBatchFactory& make_envs);
  // Whether the last train() stopped on config.interrupt before reaching total_steps.
  bool interrupted() const;
  const PolicyBundle& bundle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace langground::trainer
