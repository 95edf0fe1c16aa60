#include "trainer/policy/sdk_env_batch.h"

#include <algorithm>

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

int scenario_max_steps(Client& client, const EnvOptions& base) {
  // With an embedded server every env goes to it (another process's server on the same domain
  // is not this run's).
  if (client.embedded_server_id() != 0) return client.make_env(base).spec().max_steps;
  int longest = 0;
  for (const ServerInfo& server : client.servers()) {
    if (server.protocol_version != client.options().protocol_version) continue;  // no env of the run goes there
    EnvOptions one = base;
    one.server_id = server.id;
    try {
      longest = std::max(longest, client.make_env(one).spec().max_steps);
    } catch (const ServerError& e) {
      if (e.code() != ErrorCode::kCapacity) throw;
    }
  }
  // None known or none with room: the server make_env picks, which names the problem if it fails.
  return longest > 0 ? longest : client.make_env(base).spec().max_steps;
}

int scenario_object_slots(Client& client, const EnvOptions& base) {
  return static_cast<int>(client.make_env(base).reset().info.truth.objects.size());
}

SdkEnvBatch::SdkEnvBatch(Client& client, int count, const EnvOptions& base)
    : envs_(VectorEnv::make(client, count, base, /*autoreset=*/true)) {}

int SdkEnvBatch::max_steps() const {
  int longest = 0;
  for (size_t i = 0; i < envs_.size(); ++i) longest = std::max(longest, envs_.env(i).spec().max_steps);
  return longest;
}

}  // namespace langground::trainer
