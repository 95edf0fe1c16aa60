// Greedy evaluation: accuracy (fraction of episodes that end with the correct object) with a 95%
// Wilson interval and a per-instruction breakdown; optional episode videos.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "langground/types.h"
#include "trainer/policy/env_batch.h"

namespace langground::trainer {

class Encoder;
class PolicyNet;
class Vocabulary;

// Every episode ends one of three ways: the correct object (a success), another object
// (`wrong_object`), or the step limit (`timeouts`); the split says whether a policy confuses the
// objects or fails to reach any.
struct InstructionScore {
  int episodes = 0, successes = 0, wrong_object = 0, timeouts = 0;
};

struct EvalResult {
  int episodes = 0, successes = 0, wrong_object = 0, timeouts = 0;
  double accuracy = 0, ci_low = 0, ci_high = 0;
  double mean_reward = 0, mean_steps = 0;
  std::map<std::string, InstructionScore> per_instruction;
  // What the wrong-object episodes reached: (target class, reached class) -> episodes, and how
  // many reached (one of) the objects nearest the target, beside how many would if each had
  // reached one of the other objects at random (the sum of nearest / others). Near misses well
  // above that point at aim (navigation); at it, at grounding.
  std::map<std::pair<std::string, std::string>, int> confusions;
  int wrong_nearest = 0;
  double wrong_nearest_chance = 0;
  // Which checkpoint was evaluated (file_fingerprint of the policy file) and how long it had
  // trained; empty and -1 for the oracle. Written to the JSON when set.
  std::string policy_fingerprint;
  int64_t policy_env_steps = -1;
  // A policy with a target head (PolicyConfig::target_slots): how many counted episodes its head
  // named the correct slot at their first step, in all and among the failures. A failure whose
  // head was right is one the network told apart and the actor still missed. -1: no head.
  int target_head_correct = -1, target_head_correct_in_failures = -1;
  // What was evaluated on (report checks a result against the run and its file name); written
  // to the JSON when `difficulty` is set.
  std::string difficulty, split, scenario;
  uint64_t seed = 0;
  int envs = 0;
  std::string to_json() const;
};

// 95% Wilson score interval for k successes in n trials.
void wilson_interval(int k, int n, double* low, double* high);

// Chooses actions for a batch: obs -> one action per env.
using ActionChooser = std::function<void(const std::vector<StepResult>& obs, std::vector<int>& actions)>;

// Runs `episodes` episodes split evenly over the batch's envs (so short episodes are not
// over-counted) and tallies them. `record` (may be empty) sees every step of env 0 for videos.
using StepRecorder = std::function<void(const StepResult& before, int action, const StepResult& after)>;
// `first_step_guess` (may be null): per env, the slot its running episode's first step named (the
// target head's guess, written by greedy_policy), scored against the episode's ground truth.
EvalResult run_episodes(EnvBatch& envs, int episodes, uint64_t seed, const ActionChooser& choose,
                        const StepRecorder& record = {}, const std::vector<int>* first_step_guess = nullptr);

// The greedy (argmax) policy of `net` as an ActionChooser; keeps its own recurrent state. With
// `first_step_guess` and a net with a target head, it writes there, for each env at an episode's
// first step, the slot the head names (resized to `batch`).
ActionChooser greedy_policy(PolicyNet& net, const Vocabulary& vocab, const Encoder* encoder, size_t batch,
                            std::vector<int>* first_step_guess = nullptr);

// Writes episode videos (instruction and step reward drawn on upscaled frames) to
// DIR/episode_<k>.avi (MJPG), at most `max_episodes` episodes.
class VideoRecorder {
 public:
  VideoRecorder(std::string dir, int max_episodes, int scale = 4);
  ~VideoRecorder();
  void operator()(const StepResult& before, int action, const StepResult& after);
  int written() const { return written_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int written_ = 0;
};

}  // namespace langground::trainer
