#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "trainer/policy/policy_net.h"

namespace langground::trainer {
namespace {

PolicyConfig config(const std::string& encoder) {
  PolicyConfig c;
  c.encoder = encoder;
  c.vocab_size = 12;
  return c;
}

TEST(PolicyNet, GatedAttentionOnTheLatentHasThePapersShapes) {
  auto net = make_policy(config("draw"));
  auto tokens = torch::tensor({{1, 2, 3, 0}, {4, 5, 6, 7}}, torch::kInt64);
  auto lengths = torch::tensor({3, 4}, torch::kInt64);
  auto ins = net->embed_instructions(tokens, lengths);
  EXPECT_EQ(ins.sizes(), (std::vector<int64_t>{2, 256}));
  auto out = net->step(torch::randn({2, 500}), ins, torch::zeros({2}, torch::kInt64), net->initial_state(2));
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(out.value.sizes(), (std::vector<int64_t>{2}));
  EXPECT_EQ(out.next.h.sizes(), (std::vector<int64_t>{2, 256}));
  // The gate is sized to the latent: 256 -> 500.
  bool found = false;
  for (const auto& p : net->named_parameters())
    if (p.key() == "gate.weight") {
      EXPECT_EQ(p.value().sizes(), (std::vector<int64_t>{500, 256}));
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(PolicyNet, TheTargetHeadNamesASlotPerRowOnlyWhenConfigured) {
  for (const std::string encoder : {"draw", "conv"}) {
    PolicyConfig c = config(encoder);
    c.frame_height = c.frame_width = 64;
    auto ins_of = [](PolicyNet& n) {
      return n.embed_instructions(torch::tensor({{1, 2}, {3, 0}}, torch::kInt64), torch::tensor({2, 1}, torch::kInt64));
    };
    const at::Tensor features = encoder == "conv" ? torch::rand({2, 3, 64, 64}) : torch::randn({2, 500});
    const at::Tensor steps = torch::zeros({2}, torch::kInt64);
    auto plain = make_policy(c);
    EXPECT_FALSE(plain->step(features, ins_of(*plain), steps, plain->initial_state(2)).target_logits.defined());
    c.target_slots = 5;
    auto headed = make_policy(c);
    const PolicyStep out = headed->step(features, ins_of(*headed), steps, headed->initial_state(2));
    EXPECT_EQ(out.target_logits.sizes(), (std::vector<int64_t>{2, 5})) << encoder;
    // The head adds its own weight and bias and changes nothing else.
    EXPECT_EQ(headed->parameters().size(), plain->parameters().size() + 2) << encoder;
  }
}

TEST(PolicyNet, TargetSlotsRoundTripAndDefaultToNone) {
  PolicyConfig c = config("draw");
  c.target_slots = 5;
  EXPECT_EQ(PolicyConfig::from_json(c.to_json()).target_slots, 5);
  nlohmann::json older = nlohmann::json::parse(config("draw").to_json());
  older.erase("target_slots");  // a checkpoint written before the head existed
  EXPECT_EQ(PolicyConfig::from_json(older.dump()).target_slots, 0);
  c.target_slots = 1;
  try {
    c.validate();
    FAIL() << "a one-slot target head was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target_slots = 1"), std::string::npos) << e.what();
  }
}

TEST(PolicyNet, ConvBaselineFlattensTo8704AtThePapersFrameSize) {
  auto net = make_policy(config("conv"));
  std::map<std::string, std::vector<int64_t>> shapes;
  for (const auto& p : net->named_parameters()) shapes[p.key()] = p.value().sizes().vec();
  EXPECT_EQ(shapes["fuse.weight"], (std::vector<int64_t>{256, 8704}));
  EXPECT_EQ(shapes["gate.weight"], (std::vector<int64_t>{64, 256}));
  EXPECT_EQ(shapes["actor.weight"], (std::vector<int64_t>{3, 288}));
  EXPECT_EQ(shapes["time.weight"], (std::vector<int64_t>{31, 32}));
  auto ins = net->embed_instructions(torch::tensor({{1, 2}}, torch::kInt64), torch::tensor({2}, torch::kInt64));
  auto out = net->step(torch::rand({1, 3, 168, 300}), ins, torch::tensor({5}, torch::kInt64), net->initial_state(1));
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{1, 3}));
}

// A step past the time embedding's rows (a scenario edited to longer episodes) is an error, not
// the last row again.
TEST(PolicyNet, ConvStepPastTheTimeEmbeddingIsRefused) {
  auto net = make_policy(config("conv"));
  auto ins = net->embed_instructions(torch::tensor({{1, 2}}, torch::kInt64), torch::tensor({2}, torch::kInt64));
  auto frames = torch::rand({1, 3, 168, 300});
  EXPECT_NO_THROW(net->step(frames, ins, torch::tensor({30}, torch::kInt64), net->initial_state(1)));
  try {
    net->step(frames, ins, torch::tensor({31}, torch::kInt64), net->initial_state(1));
    FAIL() << "step 31 of a 30-step embedding was taken";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("step 31 is past its time embedding (episodes of 30 steps)"),
              std::string::npos)
        << e.what();
  }
}

// bf16 conv layers: same parameters (float32), outputs and gradients close to the fp32 network's.
TEST(PolicyNet, Bf16ConvStackTracksFloat32) {
  torch::manual_seed(3);
  PolicyConfig c16 = config("conv");
  c16.conv_precision = "bf16";
  auto fp32 = make_policy(config("conv"));
  auto bf16 = make_policy(c16);
  copy_parameters(*bf16, *fp32);
  auto frames = torch::rand({2, 3, 168, 300});
  auto tokens = torch::tensor({{1, 2}, {3, 0}}, torch::kInt64);
  auto lengths = torch::tensor({2, 1}, torch::kInt64);
  auto run = [&](PolicyNet& net) {
    auto out = net.step(frames, net.embed_instructions(tokens, lengths), torch::tensor({0, 4}, torch::kInt64),
                        net.initial_state(2));
    (out.value.sum() + out.logits.pow(2).sum()).backward();
    return out;
  };
  auto a = run(*fp32);
  auto b = run(*bf16);
  EXPECT_EQ(b.value.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(torch::allclose(a.value, b.value, 0.05, 0.02)) << a.value << b.value;
  EXPECT_TRUE(torch::allclose(a.logits, b.logits, 0.05, 0.01)) << a.logits << b.logits;
  for (const auto& name : {"conv1.weight", "conv3.bias", "fuse.weight"}) {
    at::Tensor ga = fp32->named_parameters()[name].grad(), gb = bf16->named_parameters()[name].grad();
    ASSERT_TRUE(gb.defined()) << name;
    EXPECT_EQ(gb.scalar_type(), torch::kFloat32) << name;
    double cosine = (ga * gb).sum().item<double>() / (ga.norm() * gb.norm()).item<double>();
    EXPECT_GT(cosine, 0.98) << name;
  }
}

// A training rollout (begin_rollout .. finish_backward) forms the 8704 -> 256 layer's gradient in
// one product over all steps: it must equal what plain autograd sums step by step.
TEST(PolicyNet, ConvRolloutGradientsEqualPlainAutograd) {
  torch::manual_seed(5);
  auto plain = make_policy(config("conv"));
  auto rollout = make_policy(config("conv"));
  copy_parameters(*rollout, *plain);
  const int64_t steps = 3, batch = 2;
  auto frames = torch::rand({steps, batch, 3, 168, 300});
  auto tokens = torch::tensor({{1, 2}, {3, 0}}, torch::kInt64);
  auto lengths = torch::tensor({2, 1}, torch::kInt64);
  auto run = [&](PolicyNet& net, bool as_rollout) {
    net.zero_grad();
    auto ins = net.embed_instructions(tokens, lengths);
    RecurrentState s = net.initial_state(batch);
    if (as_rollout) net.begin_rollout(steps, batch);
    at::Tensor loss = torch::zeros({});
    for (int64_t t = 0; t < steps; ++t) {
      auto out = net.step(frames[t], ins, torch::full({batch}, t, torch::kInt64), s);
      loss = loss + out.value.pow(2).sum() + out.logits.pow(2).sum() * (t + 1);
      s = out.next;
    }
    loss.backward();
    if (as_rollout) net.finish_backward();
    return loss.item<double>();
  };
  EXPECT_NEAR(run(*plain, false), run(*rollout, true), 1e-4);
  auto pa = plain->named_parameters(), pb = rollout->named_parameters();
  for (const auto& name : {"fuse.weight", "fuse.bias", "conv1.weight", "lstm.weight_ih", "gate.weight"}) {
    at::Tensor ga = pa[name].grad(), gb = pb[name].grad();
    ASSERT_TRUE(ga.defined() && gb.defined()) << name;
    EXPECT_GT(ga.abs().max().item<double>(), 0.0) << name;
    EXPECT_TRUE(torch::allclose(ga, gb, 1e-3, 1e-6)) << name << ": max diff " << (ga - gb).abs().max().item<double>();
  }
  // One grad-mode step more than the rollout was begun for is refused with the counts.
  rollout->begin_rollout(1, batch);
  auto ins = rollout->embed_instructions(tokens, lengths);
  RecurrentState s = rollout->step(frames[0], ins, torch::zeros({batch}, torch::kInt64),
                                   rollout->initial_state(batch)).next;
  try {
    rollout->step(frames[1], ins, torch::ones({batch}, torch::kInt64), s);
    FAIL() << "a second step of a 1-step rollout was accepted";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("step 2 of a rollout begun for 1"), std::string::npos) << e.what();
  }
}

TEST(PolicyNet, InstructionEmbeddingIgnoresPadding) {
  auto net = make_policy(config("vae"));
  auto a = net->embed_instructions(torch::tensor({{3, 4, 0, 0}}, torch::kInt64), torch::tensor({2}, torch::kInt64));
  auto b = net->embed_instructions(torch::tensor({{3, 4}}, torch::kInt64), torch::tensor({2}, torch::kInt64));
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6)) << (a - b).abs().max().item<float>();
}

// make_policy(c) must throw std::invalid_argument whose message contains `expected`.
void expect_rejected(const PolicyConfig& c, const std::string& expected) {
  try {
    make_policy(c);
    FAIL() << "accepted a config that should name " << expected;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(PolicyNet, BadConfigNamesTheField) {
  expect_rejected(config("transformer"), "encoder = transformer");
  PolicyConfig round = PolicyConfig::from_json(config("conv").to_json());
  EXPECT_EQ(round.to_json(), config("conv").to_json());
  PolicyConfig c = config("conv");
  c.conv_precision = "fp16";
  expect_rejected(c, "conv_precision = fp16");
  c = config("draw");
  c.conv_precision = "bf16";
  expect_rejected(c, "encoder = draw");
}

}  // namespace
}  // namespace langground::trainer
