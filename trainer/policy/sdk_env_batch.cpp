#include "trainer/policy/sdk_env_batch.h"

namespace langground::trainer {

EnvOptions env_options(const std::string& scenario, const std::string& difficulty, const std::string& split,
                       int width, int height, uint64_t seed, double living_reward) {
  EnvOptions e;
  e.scenario = scenario;
  e.difficulty = difficulty;
  e.split = split;
  e.width = width;
  e.height = height;
  e.seed = seed;
  e.living_reward = living_reward;
  return e;
}

SdkEnvBatch::SdkEnvBatch(Client& client, int count, const EnvOptions& base)
    : envs_(VectorEnv::make(client, count, base, /*autoreset=*/true)) {}

}  // namespace langground::trainer
