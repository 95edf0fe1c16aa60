// Which classes may stand beside the correct object as distractors (the benchmark's rule).
#pragma once

#include <vector>

#include "server/sim/scenario.h"

namespace langground::sim {

// Classes allowed as distractors for `ins` when `correct_class` is the correct object:
// plain instructions: every class that is not a target; "largest": classes smaller than the
// correct one by more than 100, "smallest": larger by more than 100, plus, when the instruction
// names a color, every class of another color. Never the correct class itself.
std::vector<int> distractor_candidates(const Scenario& s, const Instruction& ins, int correct_class);

// Fills the derived fields of an instruction (superlative kind, color word) from its text.
void derive_instruction_words(Instruction& ins);

}  // namespace langground::sim
