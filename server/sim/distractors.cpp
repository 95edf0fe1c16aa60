#include "server/sim/distractors.h"

#include <algorithm>
#include <cstdint>
#include <sstream>

namespace langground::sim {

namespace {
constexpr int kSuperlativeMargin = 100;
const char* const kColorWords[] = {"red", "green", "blue", "yellow"};
}  // namespace

void derive_instruction_words(Instruction& ins) {
  std::istringstream words(ins.text);
  std::string w;
  ins.superlative = Instruction::Superlative::kNone;
  ins.color.clear();
  while (words >> w) {
    if (w == "largest") ins.superlative = Instruction::Superlative::kLargest;
    if (w == "smallest") ins.superlative = Instruction::Superlative::kSmallest;
    for (const char* c : kColorWords)
      if (w == c) ins.color = w;
  }
}

std::vector<int> distractor_candidates(const Scenario& s, const Instruction& ins,
                                       int correct_class) {
  std::vector<int> out;
  const ObjectClass& correct = s.classes[correct_class];
  for (int c = 0; c < static_cast<int>(s.classes.size()); ++c) {
    if (c == correct_class) continue;
    const ObjectClass& k = s.classes[c];
    bool ok;
    switch (ins.superlative) {
      case Instruction::Superlative::kNone:
        ok = std::find(ins.targets.begin(), ins.targets.end(), c) == ins.targets.end();
        break;
      case Instruction::Superlative::kLargest:
        ok = int64_t{k.size} < int64_t{correct.size} - kSuperlativeMargin || (!ins.color.empty() && k.color != ins.color);
        break;
      case Instruction::Superlative::kSmallest:
        ok = int64_t{k.size} > int64_t{correct.size} + kSuperlativeMargin || (!ins.color.empty() && k.color != ins.color);
        break;
      default: ok = false;
    }
    if (ok) out.push_back(c);
  }
  return out;
}

}  // namespace langground::sim
