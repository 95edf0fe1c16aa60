// Episode generation (every instruction, every difficulty), rewards, termination, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "server/sim/distractors.h"
#include "server/sim/env.h"

namespace langground::sim {
namespace {

std::shared_ptr<const Scenario> benchmark() {
  static auto s = std::make_shared<const Scenario>(benchmark_scenario());
  return s;
}

Env make_env(Difficulty d, Split split, uint64_t seed) {
  EnvConfig c;
  c.difficulty = d;
  c.split = split;
  c.seed = seed;
  return Env(benchmark(), c);
}

bool is_target(const Instruction& ins, int cls) {
  return std::find(ins.targets.begin(), ins.targets.end(), cls) != ins.targets.end();
}

// Checks one generated episode against the benchmark's rules.
void check_episode(const Env& env) {
  const Scenario& s = env.scenario();
  const EpisodeState& st = env.state();
  const Instruction& ins = env.instruction();
  ASSERT_EQ(st.objects.size(), 5u);
  const int correct = st.objects[st.correct_slot].class_index;
  EXPECT_TRUE(is_target(ins, correct)) << ins.text;
  std::set<int> classes;
  for (const PlacedObject& o : st.objects) classes.insert(o.class_index);
  EXPECT_EQ(classes.size(), 5u) << "classes must be distinct: " << ins.text;
  for (int k = 0; k < 5; ++k) {
    if (k == st.correct_slot) continue;
    const ObjectClass& d = s.classes[st.objects[k].class_index];
    const ObjectClass& c = s.classes[correct];
    switch (ins.superlative) {
      case Instruction::Superlative::kNone:
        EXPECT_FALSE(is_target(ins, st.objects[k].class_index)) << ins.text << ": " << d.name;
        break;
      case Instruction::Superlative::kLargest:
        EXPECT_TRUE(d.size < c.size - 100 || (!ins.color.empty() && d.color != ins.color))
            << ins.text << ": " << d.name << " vs " << c.name;
        break;
      case Instruction::Superlative::kSmallest:
        EXPECT_TRUE(d.size > c.size + 100 || (!ins.color.empty() && d.color != ins.color))
            << ins.text << ": " << d.name << " vs " << c.name;
        break;
    }
  }
}

TEST(Episode, EveryInstructionAndTargetCanBePosed) {
  const Scenario& s = *benchmark();
  for (const auto* list : {&s.train, &s.test})
    for (const Instruction& ins : *list)
      for (int t : ins.targets)
        EXPECT_GE(distractor_candidates(s, ins, t).size(), 4u) << ins.text << " / " << s.classes[t].name;
}

TEST(Episode, EveryInstructionFollowsTheRulesInEveryDifficulty) {
  const Scenario& s = *benchmark();
  for (Split split : {Split::kTrain, Split::kTest}) {
    for (Difficulty d : {Difficulty::kEasy, Difficulty::kMedium, Difficulty::kHard}) {
      Env env = make_env(d, split, 7);
      std::set<int> seen_instructions;
      const size_t n = s.instructions(split).size();
      for (int e = 0; e < 3000 && seen_instructions.size() < n; ++e) {
        env.reset();
        seen_instructions.insert(env.state().instruction_index);
        check_episode(env);
        if (::testing::Test::HasFailure()) return;
      }
      EXPECT_EQ(seen_instructions.size(), n) << "every instruction is drawn";
    }
  }
}

TEST(Episode, SuperlativeCorrectObjectIsTheExtremeOfItsColor) {
  // "largest red object": the correct object is larger than every other red object present.
  const Scenario& s = *benchmark();
  Env env = make_env(Difficulty::kEasy, Split::kTrain, 11);
  int checked = 0;
  for (int e = 0; e < 4000; ++e) {
    env.reset();
    const Instruction& ins = env.instruction();
    if (ins.superlative == Instruction::Superlative::kNone) continue;
    const EpisodeState& st = env.state();
    const ObjectClass& c = s.classes[st.objects[st.correct_slot].class_index];
    for (int k = 0; k < 5; ++k) {
      if (k == st.correct_slot) continue;
      const ObjectClass& d = s.classes[st.objects[k].class_index];
      if (!ins.color.empty() && d.color != ins.color) continue;
      if (ins.superlative == Instruction::Superlative::kLargest) EXPECT_LT(d.size, c.size) << ins.text;
      else EXPECT_GT(d.size, c.size) << ins.text;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Episode, PositionsPerDifficulty) {
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Env easy = make_env(Difficulty::kEasy, Split::kTrain, seed);
    EXPECT_DOUBLE_EQ(easy.state().agent.x, 128);
    EXPECT_DOUBLE_EQ(easy.state().agent.y, 512);
    EXPECT_EQ(easy.state().agent.angle, 0u);
    for (int k = 0; k < 5; ++k) {
      EXPECT_DOUBLE_EQ(easy.state().objects[k].x, 256);
      EXPECT_DOUBLE_EQ(easy.state().objects[k].y, 384 + 64 * k);
    }
    Env medium = make_env(Difficulty::kMedium, Split::kTrain, seed);
    for (int k = 0; k < 5; ++k) {
      const double x = medium.state().objects[k].x;
      EXPECT_GE(x, 192);
      EXPECT_LE(x, 351);
      EXPECT_EQ(x, std::floor(x));
      EXPECT_DOUBLE_EQ(medium.state().objects[k].y, 384 + 64 * k);
    }
    Env hard = make_env(Difficulty::kHard, Split::kTrain, seed);
    const EpisodeState& h = hard.state();
    std::vector<Point2> pts{{h.agent.x, h.agent.y}};
    for (const PlacedObject& o : h.objects) pts.push_back({o.x, o.y});
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_GE(pts[i].x, 32);
      EXPECT_LE(pts[i].x, 352);
      EXPECT_GE(pts[i].y, 352);
      EXPECT_LE(pts[i].y, 672);
      for (size_t j = 0; j < i; ++j)
        EXPECT_GE(std::hypot(pts[i].x - pts[j].x, pts[i].y - pts[j].y), 90.0);
    }
    const BinaryAngle a = h.agent.angle;
    EXPECT_TRUE(a == 0u || a == (1u << 30) || a == (2u << 30) || a == (3u << 30));
  }
}

TEST(Episode, SameSeedSameEpisodes) {
  for (Difficulty d : {Difficulty::kEasy, Difficulty::kMedium, Difficulty::kHard}) {
    Env a = make_env(d, Split::kTrain, 42), b = make_env(d, Split::kTrain, 42);
    for (int e = 0; e < 20; ++e) {
      for (int k = 0; k < 5; ++k) {
        EXPECT_EQ(a.state().objects[k].class_index, b.state().objects[k].class_index);
        EXPECT_EQ(a.state().objects[k].x, b.state().objects[k].x);
        EXPECT_EQ(a.state().objects[k].y, b.state().objects[k].y);
      }
      EXPECT_EQ(a.state().agent.x, b.state().agent.x);
      while (!a.done()) {
        const int action = (e + a.state().step) % 3;
        StepOutcome oa = a.step(action), ob = b.step(action);
        EXPECT_EQ(oa.reward, ob.reward);
        EXPECT_EQ(a.state().agent.x, b.state().agent.x);
        EXPECT_EQ(a.state().agent.y, b.state().agent.y);
      }
      a.reset();
      b.reset();
    }
  }
  // Different seeds give different episode sequences.
  Env a = make_env(Difficulty::kMedium, Split::kTrain, 1), b = make_env(Difficulty::kMedium, Split::kTrain, 2);
  int same = 0;
  for (int e = 0; e < 10; ++e, a.reset(), b.reset())
    same += a.state().objects[0].x == b.state().objects[0].x;
  EXPECT_LT(same, 10);
}

TEST(Episode, ReseedReproducesTheEpisode) {
  Env a = make_env(Difficulty::kHard, Split::kTest, 5);
  a.reset(99);
  const EpisodeState first = a.state();
  a.reset();
  a.reset(99);
  EXPECT_EQ(a.state().agent.x, first.agent.x);
  EXPECT_EQ(a.state().objects[3].y, first.objects[3].y);
}

// Walks straight at slot `slot` in Easy (the middle slot is dead ahead).
StepOutcome walk_into_middle(Env& env, int* steps) {
  StepOutcome o;
  *steps = 0;
  while (!env.done()) {
    o = env.step(kMoveForward);
    ++*steps;
  }
  return o;
}

// A version whose Hard region cannot hold its spacing (an edit the store would refuse; built here
// directly) makes the reset throw and leaves the env as it was: its scenario, its episode and its
// RNG stream, so the episode after it is the one it would have been.
TEST(Episode, AResetThatCannotLayOutLeavesTheEnvAsItWas) {
  auto cramped = std::make_shared<Scenario>(benchmark_scenario());
  cramped->version = 2;
  Layout& hard = cramped->hard;
  hard.region_x1 = hard.region_x0 + 10;
  hard.region_y1 = hard.region_y0 + 10;
  Env env = make_env(Difficulty::kHard, Split::kTrain, 21);
  Env untouched = make_env(Difficulty::kHard, Split::kTrain, 21);
  env.step(kTurnLeft);
  const EpisodeState before = env.state();
  env.set_scenario_at_reset(cramped);
  EXPECT_THROW(env.reset(), std::runtime_error);
  EXPECT_THROW(env.reset(77), std::runtime_error);
  EXPECT_EQ(env.scenario_ptr(), benchmark());
  EXPECT_EQ(env.config().seed, 21u);
  EXPECT_EQ(env.state().step, before.step);
  EXPECT_EQ(env.state().agent.angle, before.agent.angle);
  ASSERT_EQ(env.state().objects.size(), before.objects.size());
  for (size_t k = 0; k < before.objects.size(); ++k) EXPECT_EQ(env.state().objects[k].x, before.objects[k].x);
  env.set_scenario_at_reset(benchmark());  // back onto the version it has
  env.reset();
  untouched.reset();
  EXPECT_EQ(env.state().correct_slot, untouched.state().correct_slot);
  for (size_t k = 0; k < untouched.state().objects.size(); ++k) {
    EXPECT_EQ(env.state().objects[k].x, untouched.state().objects[k].x);
    EXPECT_EQ(env.state().objects[k].y, untouched.state().objects[k].y);
  }
}

TEST(Episode, ReachingTheCorrectObjectPaysOneAndTerminates) {
  const Scenario& s = *benchmark();
  Env env = make_env(Difficulty::kEasy, Split::kTrain, 3);
  // Put a solid object dead ahead (slot 2, y = 512) and make it the correct one.
  const int red_torch = s.find_class("RedTorch");
  std::vector<int> classes{s.find_class("GreenArmor"), s.find_class("BlueCard"), red_torch,
                           s.find_class("YellowSkull"), s.find_class("RedCard")};
  int ins = 0;
  for (size_t i = 0; i < s.train.size(); ++i)
    if (s.train[i].text == "Go to the red torch") ins = static_cast<int>(i);
  env.reset_with_objects(classes, 2, ins);
  int steps = 0;
  StepOutcome o = walk_into_middle(env, &steps);
  EXPECT_TRUE(o.terminated);
  EXPECT_FALSE(o.truncated);
  EXPECT_TRUE(o.success);
  EXPECT_EQ(o.reached_slot, 2);
  EXPECT_DOUBLE_EQ(o.reward, 1.0);
  EXPECT_LE(steps, 6);
  EXPECT_THROW(env.step(kMoveForward), std::logic_error);
}

TEST(Episode, ReachingAWrongObjectCostsAndTerminates) {
  const Scenario& s = *benchmark();
  Env env = make_env(Difficulty::kEasy, Split::kTrain, 3);
  std::vector<int> classes{s.find_class("GreenArmor"), s.find_class("BlueCard"), s.find_class("RedTorch"),
                           s.find_class("YellowSkull"), s.find_class("RedCard")};
  env.reset_with_objects(classes, 0, 0);  // the correct one is slot 0, the torch ahead is wrong
  int steps = 0;
  StepOutcome o = walk_into_middle(env, &steps);
  EXPECT_TRUE(o.terminated);
  EXPECT_FALSE(o.success);
  EXPECT_EQ(o.reached_slot, 2);  // the torch ahead, not the correct slot 0
  EXPECT_DOUBLE_EQ(o.reward, -0.2);
}

TEST(Episode, StepLimitTruncatesWithTheLivingReward) {
  EnvConfig c;
  c.seed = 1;
  c.living_reward = -0.005;
  Env env(benchmark(), c);
  StepOutcome o;
  int steps = 0;
  while (!env.done()) {
    o = env.step(kTurnLeft);  // spinning in place never reaches anything
    ++steps;
    if (!env.done()) {
      EXPECT_DOUBLE_EQ(o.reward, -0.005);
    }
  }
  EXPECT_EQ(steps, 30);
  EXPECT_TRUE(o.truncated);
  EXPECT_FALSE(o.terminated);
  EXPECT_EQ(o.reached_slot, -1);
  EXPECT_DOUBLE_EQ(o.reward, -0.005);
  EXPECT_EQ(env.state().tic, 150);
}

TEST(Episode, BadActionsAreRejectedWithTheValue) {
  Env env = make_env(Difficulty::kEasy, Split::kTrain, 0);
  try {
    env.step(7);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("7"), std::string::npos);
  }
  EXPECT_EQ(env.state().step, 0);  // nothing changed
  EXPECT_THROW(env.step(-1), std::invalid_argument);
  EXPECT_THROW(env.reset_with_objects({0, 1}, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace langground::sim
