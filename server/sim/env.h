// One benchmark environment: episode generation, stepping, rewards, termination. Owns its RNG;
// deterministic for a seed. No rendering here: a renderer draws `state()`.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "server/sim/kinematics.h"
#include "server/sim/scenario.h"

namespace langground::sim {

struct EnvConfig {
  Difficulty difficulty = Difficulty::kEasy;
  Split split = Split::kTrain;
  uint64_t seed = 0;
  // Overrides the scenario's living reward when set (NaN = use the scenario's).
  double living_reward = std::numeric_limits<double>::quiet_NaN();
};

struct PlacedObject {
  int class_index = 0;
  double x = 0, y = 0;
};

// Ground truth of the current episode.
struct EpisodeState {
  AgentState agent;
  std::vector<PlacedObject> objects;  // objects[k] is slot k
  int correct_slot = 0;
  int instruction_index = 0;  // into scenario.instructions(split)
  int step = 0;               // steps taken this episode
  int64_t tic = 0;            // tics since the episode started (drives animation and bob)
  bool terminated = false;    // reached an object
  bool truncated = false;     // hit the step limit
  bool success = false;       // reached the correct object
};

struct StepOutcome {
  double reward = 0;
  bool terminated = false;
  bool truncated = false;
  bool success = false;
  int reached_slot = -1;  // the object slot this step reached (ends the episode), -1 if none
};

class Env {
 public:
  Env(std::shared_ptr<const Scenario> scenario, const EnvConfig& config);

  // Start a new episode (drawn from the env's RNG stream). If it throws (a pending scenario
  // version whose layout cannot be placed), the env is left as it was: same scenario, pending
  // version, episode and RNG state.
  void reset();
  // Reseed the RNG, then reset: the episode is a pure function of (scenario, config, seed).
  void reset(uint64_t seed);
  // Apply one action for tics_per_action tics. Throws std::invalid_argument for an action outside
  // [0, 3) and std::logic_error for a step after the episode ended.
  StepOutcome step(int action);

  const EpisodeState& state() const { return state_; }
  const Scenario& scenario() const { return *scenario_; }
  const std::shared_ptr<const Scenario>& scenario_ptr() const { return scenario_; }
  const EnvConfig& config() const { return config_; }
  // Switch to another version of the scenario at the next reset (a running episode keeps the
  // version it started with). Throws std::invalid_argument if the new version cannot host this
  // env's split (no instructions).
  void set_scenario_at_reset(std::shared_ptr<const Scenario> scenario);
  const Instruction& instruction() const;
  bool done() const { return state_.terminated || state_.truncated; }

  // Place a chosen set of classes in the slots (Easy/Medium rows), for reproducing known states.
  // `classes` must have object_count entries; `correct_slot` indexes them.
  void reset_with_objects(const std::vector<int>& classes, int correct_slot, int instruction_index);

 private:
  struct ResetRollback;
  void start_episode();
  void start_episode_with(const std::vector<int>& classes, int correct_slot, int instruction_index);
  void place_agent_and_objects(const std::vector<int>& classes, int instruction_index, int correct_slot);
  std::vector<int> draw_classes(const Instruction& ins, int correct_class);
  void rebuild_solids();

  void adopt_pending_scenario();

  std::shared_ptr<const Scenario> scenario_;
  std::shared_ptr<const Scenario> pending_scenario_;
  EnvConfig config_;
  std::mt19937_64 rng_;
  EpisodeState state_;
  std::vector<Obstacle> solids_;  // preallocated, rebuilt at reset
  double living_reward_ = 0;
};

}  // namespace langground::sim
