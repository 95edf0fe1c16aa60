// The slot probe's label geometry and its training: it must learn a mapping that needs the
// instruction and the features together, stay near chance where the labels carry no signal, and
// reject malformed sets with the offending values named.
#include <gtest/gtest.h>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "trainer/policy/scripted_agent.h"
#include "trainer/policy/slot_probe.h"

namespace langground::trainer {
namespace {

TEST(CorrectSlotLeftToRight, CountsObjectsFurtherLeft) {
  GroundTruth t;
  t.agent_x = 0;
  t.agent_y = 512;
  t.agent_angle_deg = 0;  // facing +x: larger y is further left
  for (double y : {448.0, 640.0, 384.0, 576.0, 512.0}) t.objects.push_back({0, "c", 256.0, y});
  const int expected[] = {3, 0, 4, 1, 2};
  for (int slot = 0; slot < 5; ++slot) {
    t.correct_slot = slot;
    EXPECT_EQ(correct_slot_left_to_right(t), expected[slot]) << "slot " << slot;
  }
  t.agent_x = 512;  // past the row, facing back at it: the order reverses
  t.agent_angle_deg = 180;
  t.correct_slot = 1;
  EXPECT_EQ(correct_slot_left_to_right(t), 4);
}

constexpr int64_t kInstructions = 3, kSlots = 5, kNoise = 8;

// Features: for each of 3 "classes", a one-hot of its slot (15 values), then noise. Instruction k
// asks for class k, so the label is readable only from features and instruction together.
ProbeSet synthetic(int64_t n, uint64_t seed, bool random_labels) {
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  ProbeSet s;
  s.features = torch::zeros({n, kInstructions * kSlots + kNoise});
  s.instruction = torch::randint(0, kInstructions, {n}, gen, torch::kInt64);
  s.label = torch::empty({n}, torch::kInt64);
  for (int64_t i = 0; i < n; ++i) {
    const at::Tensor slots = torch::randperm(kSlots, gen, torch::kInt64);
    for (int64_t c = 0; c < kInstructions; ++c) s.features[i][c * kSlots + slots[c].item<int64_t>()] = 1.0f;
    const int64_t k = s.instruction[i].item<int64_t>();
    s.label[i] = random_labels ? torch::randint(0, kSlots, {1}, gen, torch::kInt64).item<int64_t>()
                               : slots[k].item<int64_t>();
    s.target_class.push_back("class" + std::to_string(k));
  }
  s.features.slice(1, kInstructions * kSlots) = torch::randn({n, kNoise}, gen);
  return s;
}

SlotProbe make_probe() {
  const at::Tensor tokens = torch::tensor({1, 2, 3}, torch::kInt64).view({kInstructions, 1});
  return SlotProbe(tokens, torch::ones({kInstructions}, torch::kInt64), 4, kInstructions * kSlots + kNoise, kSlots, 7);
}

TEST(SlotProbe, LearnsWhatNeedsInstructionAndFeaturesTogether) {
  SlotProbe probe = make_probe();
  ProbeOptions o;
  o.epochs = 25;
  o.batch = 64;
  const std::vector<double> losses = probe.fit(synthetic(1500, 1, false), o);
  EXPECT_LT(losses.back(), losses.front() * 0.5);
  const ProbeScore held_out = probe.score(synthetic(500, 2, false));
  EXPECT_GT(held_out.accuracy(), 0.9);
  EXPECT_EQ(held_out.total, 500);
  int64_t per_class_total = 0;
  for (const auto& entry : held_out.per_class) per_class_total += entry.second.second;
  EXPECT_EQ(per_class_total, 500);
}

TEST(SlotProbe, StaysNearChanceWithoutSignal) {
  SlotProbe probe = make_probe();
  ProbeOptions o;
  o.epochs = 10;
  o.batch = 64;
  probe.fit(synthetic(1000, 3, true), o);
  EXPECT_LT(probe.score(synthetic(1000, 4, true)).accuracy(), 0.3);  // chance 0.2
}

TEST(SlotProbe, RejectsMalformedSetsNamingTheValues) {
  SlotProbe probe = make_probe();
  ProbeSet bad = synthetic(20, 5, false);
  bad.label[3] = kSlots;
  try {
    probe.score(bad);
    FAIL() << "a label outside the slots was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("outside the 5 slots"), std::string::npos) << e.what();
  }
  ProbeSet short_labels = synthetic(20, 6, false);
  short_labels.label = short_labels.label.slice(0, 0, 10);
  EXPECT_THROW(probe.fit(short_labels, ProbeOptions{}), std::invalid_argument);
  ProbeSet wide = synthetic(20, 7, false);
  wide.features = torch::zeros({20, 3});
  EXPECT_THROW(probe.score(wide), std::invalid_argument);
  EXPECT_THROW(SlotProbe(torch::ones({1, 1}, torch::kInt64), torch::ones({1}, torch::kInt64), 4, 8, 1, 0),
               std::invalid_argument);
}

// Frames for the conv network: a red, a green and a blue square in a random order of three
// positions; instruction k asks for colour k, so the label needs the pixels and the instruction.
ProbeSet coloured_squares(int64_t n, uint64_t seed) {
  constexpr int64_t kSize = 48, kSquare = 12;
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  ProbeSet s;
  s.features = torch::full({n, 3, kSize, kSize}, 60, torch::kUInt8);
  s.instruction = torch::randint(0, 3, {n}, gen, torch::kInt64);
  s.label = torch::empty({n}, torch::kInt64);
  for (int64_t i = 0; i < n; ++i) {
    const at::Tensor slot_of = torch::randperm(3, gen, torch::kInt64);  // colour -> slot
    for (int64_t colour = 0; colour < 3; ++colour) {
      const int64_t x0 = 2 + slot_of[colour].item<int64_t>() * 16;
      at::Tensor square = s.features[i].slice(1, 18, 18 + kSquare).slice(2, x0, x0 + kSquare);
      square.fill_(30);
      square[colour].fill_(230);
    }
    const int64_t k = s.instruction[i].item<int64_t>();
    s.label[i] = slot_of[k].item<int64_t>();
    s.target_class.push_back("colour" + std::to_string(k));
  }
  return s;
}

SlotProbe make_conv_probe() {
  const at::Tensor tokens = torch::tensor({1, 2, 3}, torch::kInt64).view({3, 1});
  return SlotProbe::for_frames(tokens, torch::ones({3}, torch::kInt64), 4, 48, 48, 3, 11);
}

TEST(SlotProbe, ConvNetworkLearnsFromPixelsAndInstruction) {
  SlotProbe probe = make_conv_probe();
  ProbeOptions o;
  o.epochs = 15;
  o.batch = 32;
  const std::vector<double> losses = probe.fit(coloured_squares(600, 1), o);
  EXPECT_LT(losses.back(), losses.front() * 0.5);
  EXPECT_GT(probe.score(coloured_squares(300, 2)).accuracy(), 0.8);  // chance 0.33
}

TEST(SlotProbe, ConvNetworkRejectsFramesOfAnotherShape) {
  SlotProbe probe = make_conv_probe();
  ProbeSet wrong = coloured_squares(4, 3);
  wrong.features = torch::zeros({4, 3, 40, 48}, torch::kUInt8);
  try {
    probe.score(wrong);
    FAIL() << "40x48 frames were accepted by a 48x48 network";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[N, 3, 48, 48]"), std::string::npos) << e.what();
  }
  ProbeSet as_float = coloured_squares(4, 4);
  as_float.features = as_float.features.to(torch::kFloat32);
  EXPECT_THROW(probe.score(as_float), std::invalid_argument);
}

TEST(LatentSpread, CountsTheDimensionsThatVaryAcrossFrames) {
  // Column 0 constant (collapsed), 1 std 0.05 (below the threshold), 2 std 0.5, 3 std 2.
  const at::Tensor base = torch::tensor({-1.0, 1.0}, torch::kFloat32).repeat({50}).unsqueeze(1);
  const at::Tensor features = torch::cat({torch::full_like(base, 0.3), 0.05 * base, 0.5 * base + 7, 2 * base}, 1);
  const LatentSpread s = latent_spread(features);
  EXPECT_EQ(s.dims, 4);
  EXPECT_EQ(s.active, 2);
  EXPECT_NEAR(s.min_active_std, 0.5, 1e-6);
  EXPECT_NEAR(s.max_std, 2.0, 1e-6);
  EXPECT_EQ(latent_spread(features, 0.01).active, 3);
  EXPECT_EQ(latent_spread(features, 5.0).active, 0);
  EXPECT_EQ(latent_spread(features, 5.0).min_active_std, 0.0);
  EXPECT_EQ(latent_spread(features, 0.5).active, 1) << "a std at the threshold is inactive";
  EXPECT_EQ(s.min_std, kActiveLatentStd);
  try {
    latent_spread(features.slice(0, 0, 1));
    FAIL() << "one row has no spread";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[1, 4]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(latent_spread(torch::zeros({4, 0})), std::invalid_argument);
}

}  // namespace
}  // namespace langground::trainer
