// An agent that reads the ground truth (agent pose, correct object's position) and walks to the
// correct object: turn towards it, then forward. It validates the env and the evaluator together
// (it should score about 1.0 on Easy) and gives an upper reference for learned policies.
#pragma once

#include <vector>

#include "langground/types.h"

namespace langground {
namespace trainer {

// One action for each env in `obs` from its ground truth (0 left, 1 right, 2 forward).
void oracle_actions(const std::vector<StepResult>& obs, std::vector<int>& actions);

}  // namespace trainer
}  // namespace langground
