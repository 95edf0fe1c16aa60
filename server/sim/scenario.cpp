#include "server/sim/scenario.h"

#include <cstdlib>
#include <stdexcept>

namespace langground::sim {

const char* to_string(Difficulty d) {
  switch (d) {
    case Difficulty::kEasy: return "easy";
    case Difficulty::kMedium: return "medium";
    case Difficulty::kHard: return "hard";
  }
  return "?";
}

const char* to_string(Split s) { return s == Split::kTrain ? "train" : "test"; }

Difficulty parse_difficulty(const std::string& text) {
  if (text == "easy") return Difficulty::kEasy;
  if (text == "medium") return Difficulty::kMedium;
  if (text == "hard") return Difficulty::kHard;
  throw std::invalid_argument("unknown difficulty '" + text + "' (expected easy, medium or hard)");
}

Split parse_split(const std::string& text) {
  if (text == "train") return Split::kTrain;
  if (text == "test") return Split::kTest;
  throw std::invalid_argument("unknown split '" + text + "' (expected train or test)");
}

const Layout& Scenario::layout(Difficulty d) const {
  switch (d) {
    case Difficulty::kEasy: return easy;
    case Difficulty::kMedium: return medium;
    case Difficulty::kHard: return hard;
  }
  return easy;
}

const std::vector<Instruction>& Scenario::instructions(Split s) const {
  return s == Split::kTrain ? train : test;
}

int Scenario::find_class(const std::string& class_name) const {
  for (size_t i = 0; i < classes.size(); ++i)
    if (classes[i].name == class_name) return static_cast<int>(i);
  return -1;
}

std::string default_data_dir() {
  if (const char* env = std::getenv("LANGGROUND_DATA_DIR"); env && *env) return env;
  return LANGGROUND_DATA_DIR;
}

const Scenario& benchmark_scenario() {
  // Loaded once, on first use; immutable afterwards, so safe to share between threads.
  static const Scenario scenario = load_scenario_file(default_data_dir() + "/benchmark.json");
  return scenario;
}

}  // namespace langground::sim
