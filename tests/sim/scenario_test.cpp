#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "server/sim/scenario.h"

namespace langground::sim {
namespace {

TEST(Scenario, BenchmarkHasTheBenchmarksFacts) {
  const Scenario& s = benchmark_scenario();
  EXPECT_EQ(s.name, "benchmark");
  ASSERT_EQ(s.classes.size(), 18u);
  EXPECT_EQ(s.train.size(), 55u);
  EXPECT_EQ(s.test.size(), 15u);
  EXPECT_EQ(s.max_steps, 30);
  EXPECT_EQ(s.tics_per_action, 5);
  EXPECT_DOUBLE_EQ(s.rewards.correct, 1.0);
  EXPECT_DOUBLE_EQ(s.rewards.wrong, -0.2);
  EXPECT_DOUBLE_EQ(s.rewards.living, 0.0);
  EXPECT_DOUBLE_EQ(s.room.x1, 384);
  EXPECT_DOUBLE_EQ(s.room.y0, 320);
  EXPECT_DOUBLE_EQ(s.room.y1, 704);
  EXPECT_EQ(s.room.light_level, 210);
  const ObjectClass& torch = s.classes[s.find_class("ShortRedTorch")];
  EXPECT_EQ(torch.sprite, "SMRT");
  EXPECT_EQ(torch.size, 828);
  EXPECT_TRUE(torch.solid);
  EXPECT_EQ(torch.frames.size(), 4u);
  EXPECT_TRUE(torch.frames[0].bright);
  const ObjectClass& armor = s.classes[s.find_class("BlueArmor")];
  EXPECT_EQ(armor.color, "red");  // Freedoom's ARM2 is red
  EXPECT_FALSE(armor.solid);
  EXPECT_DOUBLE_EQ(armor.radius, 20);
  EXPECT_EQ(s.find_class("NoSuchThing"), -1);
}

TEST(Scenario, TrainAndTestInstructionsAreDisjoint) {
  const Scenario& s = benchmark_scenario();
  std::set<std::string> train;
  for (const Instruction& i : s.train) train.insert(i.text);
  EXPECT_EQ(train.size(), 55u);
  for (const Instruction& i : s.test) EXPECT_EQ(train.count(i.text), 0u) << i.text;
}

TEST(Scenario, SuperlativesAreRecognised) {
  const Scenario& s = benchmark_scenario();
  int superlatives = 0;
  for (const auto* list : {&s.train, &s.test})
    for (const Instruction& i : *list) {
      const bool has_word = i.text.find("largest") != std::string::npos || i.text.find("smallest") != std::string::npos;
      EXPECT_EQ(has_word, i.superlative != Instruction::Superlative::kNone) << i.text;
      superlatives += has_word;
    }
  EXPECT_GT(superlatives, 0);
}

TEST(Scenario, JsonRoundTrips) {
  const Scenario& s = benchmark_scenario();
  const std::string text = scenario_to_json(s);
  Scenario again = parse_scenario_json(text, "round-trip");
  EXPECT_EQ(scenario_to_json(again), text);
}

TEST(Scenario, MissingFileNamesThePath) {
  try {
    load_scenario_file("/nonexistent/dir/scenario.json");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/scenario.json"), std::string::npos);
  }
}

TEST(Scenario, MalformedJsonNamesTheOrigin) {
  try {
    parse_scenario_json("{ not json", "my-file.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("my-file.json"), std::string::npos) << e.what();
  }
}

// Edits one field of the benchmark's JSON and expects the error to name the field and value.
void expect_rejected(const std::string& from, const std::string& to, const std::string& needle) {
  std::string text = scenario_to_json(benchmark_scenario());
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    parse_scenario_json(text, "edited");
    FAIL() << "accepted: " << to;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Scenario, ValidationNamesTheOffendingFieldAndValue) {
  expect_rejected("\"max_steps\": 30", "\"max_steps\": 0", "episode.max_steps = 0");
  expect_rejected("\"light_level\": 210", "\"light_level\": 999", "room.light_level = 999");
  expect_rejected("\"sprite\": \"SMBT\"", "\"sprite\": \"toolong\"", "sprite = toolong");
  expect_rejected("\"ShortRedTorch\",\n     \"ShortRedColumn\"", "\"NoSuchClass\",\n     \"ShortRedColumn\"",
                  "unknown class 'NoSuchClass'");
  expect_rejected("\"max_steps\": 30", "\"max_steps\": \"thirty\"", "episode.max_steps: expected an integer");
  expect_rejected("\"radius\": 16.0", "\"radius\": -3.0", "radius = -3");
}

TEST(Scenario, ParsesDifficultyAndSplitWords) {
  EXPECT_EQ(parse_difficulty("hard"), Difficulty::kHard);
  EXPECT_EQ(parse_split("test"), Split::kTest);
  EXPECT_THROW(parse_difficulty("insane"), std::invalid_argument);
  try {
    parse_split("validation");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("validation"), std::string::npos);
  }
}

}  // namespace
}  // namespace langground::sim
