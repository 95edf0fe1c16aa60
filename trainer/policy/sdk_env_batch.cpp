#include "trainer/policy/sdk_env_batch.h"

namespace langground::trainer {

SdkEnvBatch::SdkEnvBatch(Client& client, int count, const EnvOptions& base)
    : envs_(VectorEnv::make(client, count, base, /*autoreset=*/true)) {}

}  // namespace langground::trainer
