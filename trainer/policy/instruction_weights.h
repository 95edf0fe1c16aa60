// A curriculum over the train instructions: a scenario whose train list repeats each instruction
// by how often a policy got it wrong in an evaluation (eval --split train), so that episodes of
// the hard instructions come more often. The words, and so the vocabulary, stay the same.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "server/sim/scenario.h"

namespace langground::trainer {

struct InstructionTally {
  int episodes = 0, successes = 0;
};

// What weighting needs of an eval result file: the scenario it ran on, and its per-instruction
// episodes and successes.
struct TrainEvaluation {
  std::string scenario;
  std::map<std::string, InstructionTally> per_instruction;
};
// Throws std::runtime_error naming the file if it cannot be read or is not a train-split (MT) result.
TrainEvaluation read_train_evaluation(const std::string& eval_json_path);

// Copies of each of `train` (in order): 1 + round(scale x error rate), at most max_copies.
// Throws std::invalid_argument naming every instruction the evaluation has no episodes of, and
// for scale < 0 or max_copies < 1.
std::vector<int> instruction_copies(const std::vector<sim::Instruction>& train,
                                    const std::map<std::string, InstructionTally>& per_instruction,
                                    double scale, int max_copies);

// `base` named `name`, its train list the originals in order, then the extra copies.
sim::Scenario weighted_scenario(const sim::Scenario& base, const std::vector<int>& copies, const std::string& name);

}  // namespace langground::trainer
