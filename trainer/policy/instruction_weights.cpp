#include "trainer/policy/instruction_weights.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "trainer/policy/json_file.h"

namespace langground::trainer {

TrainEvaluation read_train_evaluation(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  const std::string split = j.value("split", "");
  if (split != "train")
    throw std::runtime_error("the evaluation '" + path + "' is of split '" + split +
                             "'; weighting the train instructions needs an MT one (eval --split train)");
  if (!j.contains("per_instruction") || !j["per_instruction"].is_object())
    throw std::runtime_error("the evaluation '" + path + "' has no per_instruction breakdown");
  TrainEvaluation out;
  out.scenario = j.value("scenario", "benchmark");
  for (const auto& [text, s] : j["per_instruction"].items())
    out.per_instruction[text] = {s.value("episodes", 0), s.value("successes", 0)};
  return out;
}

std::vector<int> instruction_copies(const std::vector<sim::Instruction>& train,
                                    const std::map<std::string, InstructionTally>& per_instruction,
                                    double scale, int max_copies) {
  if (!(scale >= 0)) throw std::invalid_argument("scale " + std::to_string(scale) + ": expected >= 0");
  if (max_copies < 1) throw std::invalid_argument("max copies " + std::to_string(max_copies) + ": expected >= 1");
  std::vector<int> copies;
  std::ostringstream unseen;
  int missing = 0;
  for (const sim::Instruction& ins : train) {
    auto it = per_instruction.find(ins.text);
    if (it == per_instruction.end() || it->second.episodes <= 0) {
      unseen << (missing++ ? ", '" : "'") << ins.text << "'";
      continue;
    }
    const double error = 1.0 - static_cast<double>(it->second.successes) / it->second.episodes;
    copies.push_back(std::min(max_copies, 1 + static_cast<int>(std::floor(scale * error + 0.5))));
  }
  if (missing)
    throw std::invalid_argument("the evaluation has no episodes of " + std::to_string(missing) + " of the " +
                                std::to_string(train.size()) + " train instructions (" + unseen.str() +
                                "); evaluate with more --episodes");
  return copies;
}

sim::Scenario weighted_scenario(const sim::Scenario& base, const std::vector<int>& copies, const std::string& name) {
  if (copies.size() != base.train.size())
    throw std::invalid_argument(std::to_string(copies.size()) + " copy counts for " +
                                std::to_string(base.train.size()) + " train instructions");
  sim::Scenario s = base;
  s.name = name;
  s.version = 1;
  for (size_t i = 0; i < copies.size(); ++i)
    for (int k = 1; k < copies[i]; ++k) s.train.push_back(base.train[i]);
  return s;
}

}  // namespace langground::trainer
