// Library forms of the phase-2 commands, so `run` can chain them and tests can call them.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "trainer/connection.h"
#include "trainer/policy/a3c_config.h"
#include "trainer/policy/evaluate.h"

namespace langground::trainer {

struct TrainPolicyOptions {
  std::string encoder = "draw";  // draw | vae | conv
  std::string encoder_checkpoint;
  std::string conv_precision = "fp32";  // conv: fp32 | bf16 (PolicyConfig::conv_precision)
  std::string difficulty = "easy";
  std::string out_dir;
  std::string label;  // row name in the results table; empty: derived
  std::string scenario = "benchmark";
  std::string scenario_file;  // vocabulary source; empty: the built-in benchmark
  std::string init_policy;    // warm start from this policy.pt (warm_start_policy); empty: fresh weights
  int workers = 2, rollout = 20, threads_per_worker = 0;
  std::optional<int> envs_per_worker;  // unset: default_envs_per_worker(encoder)
  int rollout_epochs = 1;   // A3CConfig::rollout_epochs: 1 is A3C, K > 1 adds PPO-clipped replays
  double ratio_clip = 0.2;  // A3CConfig::ratio_clip
  double target_coef = 0;   // A3CConfig::target_coef; > 0 gives the policy a target head
  int64_t total_steps = 200000;
  double tau = 1.0, entropy = 0.01;
  std::optional<double> lr;  // unset: default_learning_rate(encoder, optimizer)
  // Reward of a training step that reaches nothing (evaluation always uses 0). The
  // benchmark's suggested -0.005 makes waiting cost something: on the main job's latents, 400 k
  // steps, four pairs, greedy MT 0.41 -> 0.46 and ZSL 0.35 -> 0.40 on average, MT episodes out of
  // time 57-150 -> 2-50 of 500 (README).
  double living_reward = -0.005;
  std::string optimizer = "adam";
  std::string update_order = "rounds";  // rounds | arrival (A3CConfig::update_order)
  std::string lr_schedule = "constant";  // constant | linear (A3CConfig::lr_schedule)
  uint64_t seed = 1;
  double log_every_s = 5;
  const std::atomic<bool>* interrupt = nullptr;  // see A3CConfig::interrupt
};
// The learning rate a run gets without --lr: 1e-3 (the seed's), but 1e-4 for the conv baseline
// with Adam. End to end from pixels Adam at 1e-3 left A3C-GA at chance through 2.4 M steps; at
// 1e-4 it learns (Easy MT 0.98 / ZSL 0.93 at 3.95 M steps, README).
double default_learning_rate(const std::string& encoder, const std::string& optimizer);
// The envs each worker steps without --envs-per-worker: 16 for a latent policy, 8 for the conv
// baseline. The frozen encoder's batch runs 1.6x the env steps/s at 16 with the same learning per
// env step; the conv rollout's activations stop fitting in cache past 8 (125 steps/s at 32).
int default_envs_per_worker(const std::string& encoder);
// Returns false when options.interrupt stopped the run early (its checkpoint is written).
bool train_policy(Client& client, const TrainPolicyOptions& options);
// The A3C settings train_policy runs with (not yet validated), so a caller can check them before
// the run's earlier stages: a3c_config(options).validate().
A3CConfig a3c_config(const TrainPolicyOptions& options);

struct EvalOptions {
  std::string policy;     // DIR/policy.pt; empty with agent == "oracle"
  std::string agent = "policy";  // policy | oracle (ground-truth scripted agent)
  std::string difficulty = "easy";
  std::string split = "train";  // train = MT, test = ZSL
  int episodes = 500, envs = 16;
  uint64_t seed = 1000003;
  int videos = 0;
  std::string video_dir, out;  // out: the result JSON; empty: none (the CLI's default is DIR/eval-<difficulty>-<mt|zsl>.json)
  // out is the run's own Table 1 cell: a result over more episodes already there stays (a short
  // evaluation for videos does not replace it).
  bool keep_longer_result = false;
  std::string scenario = "benchmark";
};
EvalResult evaluate_policy(Client& client, const EvalOptions& options);
std::string describe(const EvalResult& r, const std::string& title, int per_instruction_lines);

}  // namespace langground::trainer
