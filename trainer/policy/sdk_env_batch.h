// EnvBatch over the client SDK's VectorEnv (remote or embedded servers, all through DDS).
#pragma once

#include <memory>
#include <string>

#include "langground/langground.h"
#include "trainer/policy/env_batch.h"

namespace langground::trainer {

// The env options every phase-2 command asks for: a scenario, difficulty, instruction split, frame
// size (the encoder's, or the conv baseline's 300x168), seed and living reward.
EnvOptions env_options(const std::string& scenario, const std::string& difficulty, const std::string& split,
                       int width, int height, uint64_t seed, double living_reward);

// The longest step limit `base`'s scenario has on any server a run may place its envs on: the
// embedded server when the client has one, else each known server of the client's protocol
// version, asked through one env of it (a server that is full is skipped, since no env of the run
// lands there either). Throws the SDK's error when no server can take an env.
int scenario_max_steps(Client& client, const EnvOptions& base);

// The objects in one layout of `base`'s scenario (the target head's slots), from one env's first
// episode: a scenario places the same number in every layout of a difficulty.
int scenario_object_slots(Client& client, const EnvOptions& base);

class SdkEnvBatch : public EnvBatch {
 public:
  // `count` envs like `base` (env i seeded base.seed + i), auto-reset on.
  SdkEnvBatch(Client& client, int count, const EnvOptions& base);
  size_t size() const override { return envs_.size(); }
  const std::vector<StepResult>& reset(uint64_t seed) override { return envs_.reset(seed); }
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    return envs_.step(actions);
  }
  // The longest step limit among the envs (servers may each hold their own edit of the scenario).
  int max_steps() const;

 private:
  VectorEnv envs_;
};

}  // namespace langground::trainer
