// What the policy trainer and the evaluator step: a fixed set of envs with auto-reset (an env whose
// episode ends reports that step's reward and flags with the next episode's first observation).
// The real implementation goes through the client SDK (SdkEnvBatch); tests may script their own.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "langground/types.h"

namespace langground::trainer {

class EnvBatch {
 public:
  virtual ~EnvBatch() = default;
  virtual size_t size() const = 0;
  virtual const std::vector<StepResult>& reset(uint64_t seed) = 0;
  virtual const std::vector<StepResult>& step(const std::vector<int>& actions) = 0;
};

}  // namespace langground::trainer
