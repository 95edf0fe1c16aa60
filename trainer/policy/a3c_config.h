// The A3C trainer's settings, checked before a run starts and recorded next to its outputs
// (config.json). Torch-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace langground::trainer {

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
  // Weight of the target head's supervised loss (PolicyConfig::target_slots): at every step the
  // network names where the instruction's object stands among the layout's objects, labelled from
  // the env's ground truth. A denser signal for the grounding than the episode's one reward, in
  // training only (the greedy policy never reads the head). 0: plain A3C, no head needed.
  double target_coef = 0.0;
  // arrival: each worker applies its update when its rollout is done (A3C's asynchrony; the
  // result depends on thread timing). rounds: the workers update in a fixed order, round by
  // round, so a run repeats exactly for its seed on the same machine (UpdateRounds).
  std::string update_order = "arrival";
  std::string optimizer = "adam";  // adam (shared) | sgd (the seed's)
  double lr = 1e-3;
  // constant, or linear: annealed from lr to 0 at total_steps (Mnih et al.'s A3C); a lower rate
  // late in a run measured +0.03 greedy MT here (see the README).
  std::string lr_schedule = "constant";
  // Env steps, all workers together. Each worker claims a rollout's steps before it runs one,
  // so a run ends at this budget rounded up to one rollout (rollout x envs_per_worker).
  int64_t total_steps = 100000;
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
  // there; the resume is exact only from a segment boundary (from inside a segment the envs go on
  // with fresh streams, not the ones the interrupted run would have drawn).
  const std::atomic<bool>* interrupt = nullptr;
  void validate() const;  // throws std::invalid_argument naming the field and value
  std::string to_json() const;  // every setting but the interrupt flag, as a JSON object
};

// The learning rate the schedule gives after `env_steps` env steps (all workers together).
double learning_rate_at(const A3CConfig& config, int64_t env_steps);

}  // namespace langground::trainer
