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

// The object's bearing from the agent relative to where it faces, degrees in (-180, 180];
// positive is to the left.
double relative_bearing_deg(const GroundTruth& truth, const ObjectTruth& object);

// Where the correct object stands when all objects are ordered left to right as the agent faces
// them (0 = leftmost): the label of the slot probe.
int correct_slot_left_to_right(const GroundTruth& truth);

}  // namespace trainer
}  // namespace langground
