// Asynchronous advantage actor-critic (A3C) with GAE: worker threads, each with its own batch of
// envs and its own copy of the model, run n-step rollouts and apply their gradients to the shared
// model under a lock (lock-free Adam steps corrupt its moments: see the trainer notes).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "trainer/policy/env_batch.h"
#include "trainer/policy/policy_net.h"
#include "trainer/policy/vocabulary.h"

namespace langground::trainer {

class Encoder;

struct A3CConfig {
  int workers = 2;
  int envs_per_worker = 8;
  int threads_per_worker = 0;  // LibTorch intra-op threads per worker; 0: cores / workers
  int rollout = 20;
  double gamma = 0.99;
  double tau = 1.0;  // GAE lambda; the paper's baseline uses 1.0
  double entropy_coef = 0.01;
  double value_coef = 0.5;
  double grad_clip = 40.0;
  // Passes over each rollout, each one update of the shared model: 1 is A3C; K > 1 learns from
  // the rollout K - 1 more times with PPO's clipped ratio (Schulman et al. 2017), reusing its
  // advantages. With a frozen latent encoder the replays are cheap (the encoder, not the policy,
  // is a step's cost: K = 4 ran 266 env steps/s where A3C ran 297, README).
  int rollout_epochs = 1;
  double ratio_clip = 0.2;  // PPO's epsilon for the replays
  std::string optimizer = "adam";  // adam (shared) | sgd (the seed's)
  double lr = 1e-3;
  // constant, or linear: annealed from lr to 0 at total_steps (Mnih et al.'s A3C); a lower rate
  // late in a run measured +0.03 greedy MT here (see the README).
  std::string lr_schedule = "constant";
  int64_t total_steps = 100000;  // env steps, all workers together
  uint64_t seed = 1;
  // Every `segment_updates` updates of a worker its envs are reseeded and its sampler reseeded
  // from (seed, worker, segment): checkpoints are taken at those boundaries, so a resumed run
  // continues exactly as an uninterrupted one would (for one worker; with several, the order in
  // which their updates interleave is up to the OS).
  int64_t segment_updates = 200;
  double log_every_s = 5.0;
  std::string out_dir;  // checkpoint (policy.pt), train_log.csv, config.json; empty: no files
  bool quiet = false;
  // When it turns true (train-policy's SIGINT / SIGTERM handler), every worker stops after its
  // current update and the run checkpoints, so no finished update is lost. Rerunning resumes from
  // there; the resume is exact only from a segment boundary (envs restart at a reseed).
  const std::atomic<bool>* interrupt = nullptr;
  void validate() const;  // throws std::invalid_argument naming the field and value
};

// The learning rate the schedule gives after `env_steps` env steps (all workers together).
double learning_rate_at(const A3CConfig& config, int64_t env_steps);

struct TrainCounters {
  int64_t env_steps = 0;
  int64_t updates = 0;  // rollouts learned from (a rollout's replays are not counted again)
  int64_t episodes = 0;
  int64_t successes = 0;
  double wall_seconds = 0;  // accumulated over resumed runs
};

// Saved with the policy so evaluation and resumption need nothing else.
struct PolicyBundle {
  std::shared_ptr<PolicyNet> net;
  Vocabulary vocab;
  std::string encoder_checkpoint;  // draw / vae
  TrainCounters counters;
};

// The trainer writes DIR/policy.pt (policy, optimizer, counters, vocabulary, encoder path)
// atomically at segment boundaries and at the end. Throws std::runtime_error naming the path for
// a missing or damaged file.
PolicyBundle load_policy_checkpoint(const std::string& path);

// Warm start: copies the weights of the policy in `path` into `bundle` (counters and optimizer
// stay fresh), e.g. to carry a trained policy over to a further-trained encoder of the same
// shape. Returns the env steps that policy had trained for. Throws std::invalid_argument naming
// both sides when its architecture or vocabulary differs from `bundle`'s.
int64_t warm_start_policy(PolicyBundle& bundle, const std::string& path);

using EnvBatchFactory = std::function<std::unique_ptr<EnvBatch>(int worker)>;

class A3CTrainer {
 public:
  // `encoder` is required for draw / vae policies and ignored for conv.
  A3CTrainer(const A3CConfig& config, PolicyBundle bundle, std::shared_ptr<const Encoder> encoder);
  ~A3CTrainer();
  // Trains until config.total_steps env steps (or config.interrupt); resumes from out_dir/policy.pt
  // when it exists.
  TrainCounters train(const EnvBatchFactory& make_envs);
  // Whether the last train() stopped on config.interrupt before reaching total_steps.
  bool interrupted() const;
  const PolicyBundle& bundle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace langground::trainer
