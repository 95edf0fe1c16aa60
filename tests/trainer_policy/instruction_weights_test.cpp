#include "trainer/policy/instruction_weights.h"

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/trainer/test_dirs.h"
#include "trainer/policy/vocabulary.h"

namespace langground::trainer {
namespace {

std::vector<std::string> texts(const std::vector<sim::Instruction>& list) {
  std::vector<std::string> out;
  for (const sim::Instruction& i : list) out.push_back(i.text);
  return out;
}

TEST(InstructionWeights, CopiesGrowWithTheErrorRateUpToTheCap) {
  std::vector<sim::Instruction> train(4);
  train[0].text = "always right";
  train[1].text = "wrong three times in ten";
  train[2].text = "wrong once in twenty";
  train[3].text = "mostly wrong";
  const std::map<std::string, InstructionTally> tallies = {{"always right", {10, 10}},
                                                           {"wrong three times in ten", {10, 7}},
                                                           {"wrong once in twenty", {20, 19}},
                                                           {"mostly wrong", {10, 2}}};
  // 1 + round(10 x error): 1, 1 + 3, 1 + round(0.5) = 2, 1 + 8 capped at 5.
  EXPECT_EQ(instruction_copies(train, tallies, 10, 5), (std::vector<int>{1, 4, 2, 5}));
  EXPECT_EQ(instruction_copies(train, tallies, 0, 5), (std::vector<int>{1, 1, 1, 1})) << "scale 0: the scenario as it is";
  EXPECT_THROW(instruction_copies(train, tallies, -1, 5), std::invalid_argument);
  EXPECT_THROW(instruction_copies(train, tallies, 10, 0), std::invalid_argument);
}

TEST(InstructionWeights, AnInstructionTheEvaluationNeverPosedIsNamed) {
  std::vector<sim::Instruction> train(3);
  train[0].text = "seen";
  train[1].text = "never posed";
  train[2].text = "posed zero times";
  try {
    instruction_copies(train, {{"seen", {5, 5}}, {"posed zero times", {0, 0}}}, 10, 5);
    FAIL() << "an instruction without episodes was weighted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 of the 3 train instructions ('never posed', 'posed zero times')"), std::string::npos) << m;
  }
}

TEST(InstructionWeights, TheWeightedBenchmarkKeepsItsOrderWordsAndTestSplit) {
  const sim::Scenario& base = sim::benchmark_scenario();
  std::vector<int> copies(base.train.size(), 1);
  copies[2] = 3;
  copies.back() = 2;
  const sim::Scenario w = weighted_scenario(base, copies, "hard-first");
  EXPECT_EQ(w.name, "hard-first");
  ASSERT_EQ(w.train.size(), base.train.size() + 3);
  for (size_t i = 0; i < base.train.size(); ++i) EXPECT_EQ(w.train[i].text, base.train[i].text);
  EXPECT_EQ(w.train[base.train.size()].text, base.train[2].text);
  EXPECT_EQ(w.train[base.train.size() + 1].text, base.train[2].text);
  EXPECT_EQ(w.train.back().text, base.train.back().text);
  EXPECT_EQ(texts(w.test), texts(base.test));
  EXPECT_EQ(Vocabulary::from_instructions(texts(w.train)).words(),
            Vocabulary::from_instructions(texts(base.train)).words());
  EXPECT_NO_THROW(sim::validate_scenario(w));
  EXPECT_THROW(weighted_scenario(base, {1, 2}, "short"), std::invalid_argument);
}

TEST(InstructionWeights, OnlyAnMtEvaluationIsRead) {
  testing::TempDir tmp;
  const std::string mt = tmp.path + "/mt.json", zsl = tmp.path + "/zsl.json";
  std::ofstream(mt) << R"({"split": "train", "scenario": "benchmark",
    "per_instruction": {"Go to the torch": {"episodes": 8, "successes": 6}}})";
  std::ofstream(zsl) << R"({"split": "test", "scenario": "benchmark", "per_instruction": {}})";
  const TrainEvaluation e = read_train_evaluation(mt);
  EXPECT_EQ(e.scenario, "benchmark");
  ASSERT_EQ(e.per_instruction.count("Go to the torch"), 1u);
  EXPECT_EQ(e.per_instruction.at("Go to the torch").episodes, 8);
  EXPECT_EQ(e.per_instruction.at("Go to the torch").successes, 6);
  try {
    read_train_evaluation(zsl);
    FAIL() << "a ZSL result was taken";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("split 'test'"), std::string::npos) << err.what();
  }
  EXPECT_THROW(read_train_evaluation(tmp.path + "/absent.json"), std::runtime_error);
}

}  // namespace
}  // namespace langground::trainer
