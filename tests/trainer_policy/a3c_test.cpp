#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>
#include <thread>
#include <torch/torch.h>

#include "scripted_env.h"
#include "trainer/policy/a3c.h"
#include "trainer/policy/evaluate.h"
#include "trainer/policy/observation.h"

namespace langground::trainer {
namespace {

constexpr int kFrame = 64;

PolicyBundle fresh_bundle(uint64_t seed, int64_t target_slots = 0) {
  torch::manual_seed(seed);
  PolicyBundle b;
  b.vocab = Vocabulary::from_instructions(testing::ScriptedEnvBatch::instructions());
  PolicyConfig pc;
  pc.encoder = "conv";
  pc.vocab_size = b.vocab.size();
  pc.frame_height = pc.frame_width = kFrame;
  pc.hidden = 64;
  pc.gru_dim = 32;
  pc.target_slots = target_slots;
  b.net = make_policy(pc);
  return b;
}

A3CConfig small_config(int updates, const std::string& out_dir) {
  A3CConfig c;
  c.workers = 1;
  c.envs_per_worker = 8;
  c.rollout = 4;
  c.total_steps = static_cast<int64_t>(updates) * c.rollout * c.envs_per_worker;
  c.segment_updates = 5;
  c.threads_per_worker = 1;  // tiny ops: more threads only add OpenMP hand-offs
  c.seed = 3;
  c.quiet = true;
  c.out_dir = out_dir;
  return c;
}

EnvBatchFactory scripted_envs() {
  return [](int) { return std::make_unique<testing::ScriptedEnvBatch>(8, kFrame); };
}

double greedy_accuracy(PolicyBundle& b) {
  testing::ScriptedEnvBatch envs(8, kFrame);
  auto policy = greedy_policy(*b.net, b.vocab, nullptr, envs.size());
  return run_episodes(envs, 240, 99, policy).accuracy;
}

EnvBatchFactory scripted_envs_with_truth() {
  return [](int) {
    auto envs = std::make_unique<testing::ScriptedEnvBatch>(8, kFrame);
    envs->set_ground_truth();
    return envs;
  };
}

// How often the target head's most likely slot is the label, over the first steps of 64 episodes.
double target_head_accuracy(PolicyBundle& b) {
  testing::ScriptedEnvBatch envs(64, kFrame);
  envs.set_ground_truth();
  const std::vector<StepResult>& obs = envs.reset(77);
  InstructionTable table(&b.vocab);
  auto ids = torch::empty({64}, torch::kInt64);
  for (int64_t e = 0; e < 64; ++e) ids[e] = table.id(obs[e].observation.instruction);
  torch::NoGradGuard ng;
  const at::Tensor ins = b.net->embed_instructions(table.tokens(), table.lengths()).index_select(0, ids);
  const PolicyStep out =
      b.net->step(policy_features(obs, nullptr), ins, torch::zeros({64}, torch::kInt64), b.net->initial_state(64));
  return out.target_logits.argmax(1).eq(target_slot_labels(obs, 3)).to(torch::kDouble).mean().item<double>();
}

std::string temp_dir() {
  std::string t = "/tmp/langground-a3c-XXXXXX";
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp");
  return t;
}

TEST(A3C, TrainingStepsImproveATinyPolicyOnAScriptedTask) {
  PolicyBundle b = fresh_bundle(1);
  const double before = greedy_accuracy(b);
  A3CConfig cfg = small_config(120, "");
  cfg.lr = 3e-3;
  A3CTrainer trainer(cfg, b, nullptr);
  TrainCounters c = trainer.train(scripted_envs());
  EXPECT_EQ(c.updates, 120);
  EXPECT_EQ(c.env_steps, 120 * 4 * 8);
  EXPECT_EQ(c.episodes, 120 * 4 * 8);  // one-step episodes
  PolicyBundle trained = trainer.bundle();
  const double after = greedy_accuracy(trained);
  EXPECT_LT(before, 0.7);
  EXPECT_GT(after, 0.9) << "before " << before;
}

// Three-step episodes (each action counts, the reward comes at the last step) that straddle the
// 4-step rollouts: learnable only if the returns carry the reward back to the earlier steps, stop
// at episode ends, and bootstrap where an episode runs past a rollout. That last part only on the
// AVX2 kernels policy_tests pin: with the bootstrap left out it scores 0.63 on both kernels, and
// correct code 1.00 on AVX2 but 0.67 on AVX-512; the critic test below checks it on any kernels.
TEST(A3C, DelayedRewardsAcrossRolloutBoundariesAreLearned) {
  auto three_step = [](int) { return std::make_unique<testing::ScriptedEnvBatch>(8, kFrame, 3); };
  PolicyBundle b = fresh_bundle(1);
  auto accuracy = [](PolicyBundle& p) {
    testing::ScriptedEnvBatch envs(8, kFrame, 3);
    auto policy = greedy_policy(*p.net, p.vocab, nullptr, envs.size());
    return run_episodes(envs, 240, 99, policy).accuracy;
  };
  const double before = accuracy(b);
  A3CConfig cfg = small_config(240, "");
  cfg.segment_updates = 240;  // no reseed cutting episodes short
  cfg.lr = 3e-3;
  A3CTrainer trainer(cfg, b, nullptr);
  TrainCounters c = trainer.train(three_step);
  EXPECT_EQ(c.episodes, 240 * 4 * 8 / 3);  // 7,680 steps of 3-step episodes
  PolicyBundle trained = trainer.bundle();
  const double after = accuracy(trained);
  EXPECT_LT(before, 0.2);  // all three right by chance: 1 / 27
  EXPECT_GT(after, 0.8) << "before " << before;
}

// The critic's values along a fresh episode of `steps` steps, [step][env], carrying the recurrent
// state the way the rollouts do. `white_start` (if given) gets which envs began on a white frame.
std::vector<std::vector<double>> values_per_env(PolicyBundle& b, testing::ScriptedEnvBatch& envs, int steps,
                                                std::vector<bool>* white_start = nullptr) {
  torch::NoGradGuard ng;
  InstructionTable table(&b.vocab);
  RecurrentState state = b.net->initial_state(static_cast<int64_t>(envs.size()));
  const std::vector<StepResult>* obs = &envs.reset(7);
  if (white_start)
    for (const StepResult& r : *obs) white_start->push_back(r.observation.rgb[0] == 0xFF);
  std::vector<std::vector<double>> values;
  for (int t = 0; t < steps; ++t) {
    auto ids = torch::empty({static_cast<int64_t>(obs->size())}, torch::kInt64);
    auto time = torch::full({static_cast<int64_t>(obs->size())}, t, torch::kInt64);
    for (size_t e = 0; e < obs->size(); ++e) ids[e] = table.id((*obs)[e].observation.instruction);
    const at::Tensor ins = b.net->embed_instructions(table.tokens(), table.lengths()).index_select(0, ids);
    PolicyStep out = b.net->step(policy_features(*obs, nullptr), ins, time, state);
    auto v = out.value.contiguous();
    values.emplace_back(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
    state = out.next;
    obs = &envs.step(std::vector<int>(envs.size(), 0));
  }
  return values;
}

// The same, averaged over the envs.
std::vector<double> episode_values(PolicyBundle& b, testing::ScriptedEnvBatch& envs, int steps) {
  std::vector<double> means;
  for (const std::vector<double>& at_step : values_per_env(b, envs, steps))
    means.push_back(std::accumulate(at_step.begin(), at_step.end(), 0.0) / at_step.size());
  return means;
}

// The critic checks' training: 300 updates of `rollout`-step rollouts over 8 envs.
A3CConfig critic_config(int rollout) {
  constexpr int kUpdates = 300;
  A3CConfig cfg = small_config(kUpdates, "");
  cfg.rollout = rollout;
  cfg.total_steps = kUpdates * cfg.rollout * cfg.envs_per_worker;
  cfg.segment_updates = kUpdates;  // no reseed cutting episodes short
  cfg.lr = 3e-3;
  cfg.lr_schedule = "linear";  // annealed, so the values settle on the mean targets, not the last few
  cfg.gamma = 0.5;  // targets far apart, so a bootstrap from the wrong step misses them by more than 0.02
  return cfg;
}

// A fresh tiny policy trained by `cfg` on envs that `make_envs` makes (also the evaluation's envs).
PolicyBundle trained_critic(const A3CConfig& cfg,
                            const std::function<std::unique_ptr<testing::ScriptedEnvBatch>()>& make_envs) {
  PolicyBundle b = fresh_bundle(1);
  A3CTrainer trainer(cfg, b, nullptr);
  trainer.train([&](int) { return make_envs(); });
  return trainer.bundle();
}

// The bootstrap, checked through what the critic learns rather than through a policy (whose
// learning speed depends on the BLAS's rounding): three-step episodes that pay 1 at their end
// whatever the actions, over two-step rollouts, gamma 0.5. A first step never shares a rollout
// with its episode's end, so its value can only learn gamma^2 through the value of the state after
// the rollout. Measured (steps 0 / 1 / 2): 0.250 / 0.500 / 1.000 on both OpenBLAS's AVX2 and
// AVX-512 kernels; with the bootstrap left out 0.00 / 0.25 / 1.00; taken across an episode's end
// 0.27 / 0.55 / 1.07; at the step index before the rollout's end 0.03 / 0.32 / 1.00, at 0 -0.04 /
// 0.22 / 1.00. Not caught here: the bootstrap run from another recurrent state (the rollout's
// first, 0.247 / 0.494 / 0.999), since the value head reads the step index and the frames are
// noise; the next test catches it.
TEST(A3C, TheCriticLearnsReturnsThatBootstrapPastTheRolloutsEnd) {
  auto paid_at_end = [] {
    auto envs = std::make_unique<testing::ScriptedEnvBatch>(8, kFrame, 3);
    envs->set_final_reward(1.0);
    return envs;
  };
  const A3CConfig cfg = critic_config(2);
  PolicyBundle trained = trained_critic(cfg, paid_at_end);
  const std::vector<double> v = episode_values(trained, *paid_at_end(), 3);
  const double g = cfg.gamma;
  const std::string seen =
      "values " + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]);
  EXPECT_NEAR(v[0], g * g, 0.02) << seen;
  EXPECT_NEAR(v[1], g, 0.02) << seen;
  EXPECT_NEAR(v[2], 1.0, 0.02) << seen;
}

// The bootstrap's recurrent state: two-step episodes that pay 1 at their end after a white first
// frame and 0 after a black one (the second frame is grey), three-step rollouts, gamma 0.5. Every
// other rollout ends on a first step and bootstraps from a second step whose frame says nothing:
// only the recurrent state after the rollout knows what it pays, so one first step in three (the
// rollout's last) gets its return only through the bootstrap. Measured (first / second step, white
// start; black start), the same on OpenBLAS's AVX2 and AVX-512 kernels: 0.500 / 1.000; 0.000 /
// 0.000. A bootstrap value Vb that ignores the state pulls the first steps to (0.5 + 0.5 + 0.5 Vb)
// / 3 and 0.5 Vb / 3, which no Vb keeps within 0.03 of both 0.5 and 0: from the rollout's first
// recurrent state, or from the last step's input state (both zero: an episode began at each),
// 0.41 / 0.99; 0.08 / 0.00. With the bootstrap left out: 0.33 / 1.00; 0.00 / 0.00. The test above
// does not see the state: its value head reads the step index.
TEST(A3C, TheBootstrapCarriesTheRolloutsLastRecurrentState) {
  auto paid_by_first_frame = [] {
    auto envs = std::make_unique<testing::ScriptedEnvBatch>(8, kFrame, 2);
    envs->set_paid_by_first_frame();
    return envs;
  };
  const A3CConfig cfg = critic_config(3);
  PolicyBundle trained = trained_critic(cfg, paid_by_first_frame);
  std::vector<bool> white;
  const std::vector<std::vector<double>> v = values_per_env(trained, *paid_by_first_frame(), 2, &white);
  ASSERT_NE(std::count(white.begin(), white.end(), true), 0) << "no white first frame among the 8 envs";
  ASSERT_NE(std::count(white.begin(), white.end(), false), 0) << "no black first frame among the 8 envs";
  const double g = cfg.gamma;
  for (size_t e = 0; e < white.size(); ++e) {
    const double paid = white[e] ? 1.0 : 0.0;
    const std::string seen = std::string(white[e] ? "white" : "black") + " start, values " + std::to_string(v[0][e]) +
                             ", " + std::to_string(v[1][e]);
    EXPECT_NEAR(v[0][e], g * paid, 0.03) << seen;
    EXPECT_NEAR(v[1][e], paid, 0.03) << seen;
  }
}

// SGD holds no state, so nothing else would notice if its steps went nowhere or were scaled:
// one update moves each weight by -lr x its clipped gradient, so twice the rate moves it twice as far.
TEST(A3C, SgdUpdateMovesTheWeightsInProportionToTheRate) {
  std::vector<at::Tensor> moved;
  for (const double lr : {1e-2, 2e-2}) {
    PolicyBundle b = fresh_bundle(1);
    std::vector<at::Tensor> start;
    for (const auto& p : b.net->parameters()) start.push_back(p.detach().clone().flatten());
    A3CConfig cfg = small_config(1, "");
    cfg.optimizer = "sgd";
    cfg.lr = lr;
    A3CTrainer trainer(cfg, b, nullptr);
    EXPECT_EQ(trainer.train(scripted_envs()).updates, 1);
    std::vector<at::Tensor> delta;
    const auto after = trainer.bundle().net->parameters();
    for (size_t i = 0; i < after.size(); ++i) delta.push_back(after[i].detach().flatten() - start[i]);
    moved.push_back(torch::cat(delta));
  }
  EXPECT_GT(moved[0].abs().max().item<double>(), 1e-4);
  EXPECT_TRUE(torch::allclose(moved[1], 2 * moved[0], 1e-3, 1e-6))
      << "largest gap " << (moved[1] - 2 * moved[0]).abs().max().item<double>();
}

// Adam's first update moves every weight with a clear gradient by lr (m / sqrt(v) = g / |g| after
// bias correction): the zero-gradient step that allocates its state must not count as a step.
TEST(A3C, AdamsFirstUpdateIsAFullStep) {
  PolicyBundle b = fresh_bundle(1);
  std::vector<at::Tensor> start;
  for (const auto& p : b.net->parameters()) start.push_back(p.detach().clone().flatten());
  A3CConfig cfg = small_config(1, "");
  cfg.optimizer = "adam";
  cfg.lr = 1e-3;
  A3CTrainer trainer(cfg, b, nullptr);
  EXPECT_EQ(trainer.train(scripted_envs()).updates, 1);
  std::vector<at::Tensor> delta;
  const auto after = trainer.bundle().net->parameters();
  for (size_t i = 0; i < after.size(); ++i) delta.push_back(after[i].detach().flatten() - start[i]);
  const double largest = torch::cat(delta).abs().max().item<double>();
  EXPECT_GT(largest, 0.99e-3);  // 0.74e-3 when the allocating step counted
  EXPECT_LT(largest, 1.01e-3);
}

// A NaN reaching the loss (here through the critic) stops the run before its update is applied.
TEST(A3C, ANonFiniteGradientStopsTheRunBeforeTheUpdate) {
  PolicyBundle b = fresh_bundle(1);
  {
    torch::NoGradGuard no_grad;
    b.net->named_parameters()["critic.bias"].fill_(std::nan(""));
  }
  std::vector<at::Tensor> start;
  for (const auto& p : b.net->parameters()) start.push_back(p.detach().clone());
  A3CTrainer trainer(small_config(2, ""), b, nullptr);
  try {
    trainer.train(scripted_envs());
    FAIL() << "a NaN gradient was applied";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gradient norm of nan"), std::string::npos) << e.what();
  }
  const auto after = trainer.bundle().net->parameters();
  for (size_t i = 0; i < after.size(); ++i)
    EXPECT_TRUE(torch::allclose(after[i].detach(), start[i], 0, 0, /*equal_nan=*/true)) << "parameter " << i;
}

// A resume with another instruction set of the same size is refused: the embedding rows would
// belong to other words.
TEST(A3C, ResumeRefusesAnotherVocabularyOfTheSameSize) {
  const std::string dir = temp_dir();
  A3CTrainer(small_config(1, dir), fresh_bundle(1), nullptr).train(scripted_envs());
  PolicyBundle other = fresh_bundle(1);
  other.vocab = Vocabulary::from_instructions({"turn left", "turn right", "go backward"});
  ASSERT_EQ(other.vocab.size(), fresh_bundle(1).vocab.size());
  try {
    A3CTrainer(small_config(2, dir), other, nullptr).train(scripted_envs());
    FAIL() << "resumed with another vocabulary";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("its vocabulary (6 entries with padding) is not this run's"), std::string::npos)
        << e.what();
  }
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, ConcurrentWorkersStopAtTheBudgetRoundedUpToARollout) {
  // Each worker claims its rollout's env steps before it starts one, so workers running side by
  // side end at the budget, not a rollout or more past it per worker still running. In rounds
  // the last round is cut at the budget (7 or 8 updates: rounds of 3, 3 and 1 or 2).
  for (const std::string order : {"arrival", "rounds"})
    for (const int64_t budget : {7 * 4 * 8, 7 * 4 * 8 + 1}) {
      A3CConfig cfg = small_config(1, "");
      cfg.workers = 3;
      cfg.total_steps = budget;
      cfg.update_order = order;
      A3CTrainer trainer(cfg, fresh_bundle(1), nullptr);
      const TrainCounters c = trainer.train(scripted_envs());
      const int64_t rollout_steps = cfg.rollout * cfg.envs_per_worker;
      EXPECT_EQ(c.env_steps, (budget + rollout_steps - 1) / rollout_steps * rollout_steps)
          << order << ", budget " << budget;
      EXPECT_EQ(c.updates * rollout_steps, c.env_steps) << order;
    }
}

void expect_same_weights(const PolicyBundle& a, const PolicyBundle& b) {
  auto pa = a.net->parameters(), pb = b.net->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
}

TEST(A3C, RoundsRepeatARunWithSeveralWorkersExactly) {
  // Three workers whose rollouts take different times (worker 1 sleeps): in rounds their updates
  // land in the same order on the same weights every run, so two runs end in the same policy.
  auto envs = [](int w) {
    auto e = std::make_unique<testing::ScriptedEnvBatch>(8, kFrame);
    if (w == 1) e->set_step_delay(std::chrono::microseconds(300));
    return e;
  };
  std::vector<PolicyBundle> ends;
  for (int run = 0; run < 2; ++run) {
    A3CConfig cfg = small_config(30, "");
    cfg.workers = 3;
    cfg.update_order = "rounds";
    cfg.rollout_epochs = 2;  // the replays are applied within the worker's turn
    A3CTrainer trainer(cfg, fresh_bundle(6), nullptr);
    EXPECT_EQ(trainer.train(envs).updates, 30);
    ends.push_back(trainer.bundle());
  }
  expect_same_weights(ends[0], ends[1]);
}

TEST(A3C, ResumedRoundsRunEqualsAnUninterruptedOne) {
  // Two workers, 10 updates each, against 5 each and a resume: the checkpoint at a segment
  // boundary (segment_updates = 5) holds the weights both workers start the next round from.
  const std::string a_dir = temp_dir(), b_dir = temp_dir();
  auto config = [](int updates, const std::string& dir) {
    A3CConfig c = small_config(updates, dir);
    c.workers = 2;
    c.update_order = "rounds";
    return c;
  };
  A3CTrainer(config(20, a_dir), fresh_bundle(2), nullptr).train(scripted_envs());
  A3CTrainer(config(10, b_dir), fresh_bundle(2), nullptr).train(scripted_envs());
  EXPECT_EQ(load_training_checkpoint(b_dir + "/policy.pt").worker_updates, (std::vector<int64_t>{5, 5}));
  A3CTrainer(config(20, b_dir), fresh_bundle(77), nullptr).train(scripted_envs());
  const PolicyBundle a = load_policy_checkpoint(a_dir + "/policy.pt");
  const PolicyBundle b = load_policy_checkpoint(b_dir + "/policy.pt");
  expect_same_weights(a, b);
  EXPECT_EQ(a.counters.env_steps, b.counters.env_steps);
  EXPECT_EQ(a.counters.episodes, b.counters.episodes);
  std::system(("rm -rf " + a_dir + " " + b_dir).c_str());
}

// Trains `cfg` (a budget it cannot finish) from fresh weights until an interrupt 300 ms in.
struct InterruptedRun {
  TrainCounters counters;
  bool interrupted;
};
InterruptedRun train_until_interrupted(A3CConfig cfg) {
  std::atomic<bool> interrupt{false};
  cfg.interrupt = &interrupt;
  std::thread pull([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    interrupt = true;
  });
  A3CTrainer trainer(cfg, fresh_bundle(4), nullptr);
  const TrainCounters c = trainer.train(scripted_envs());
  pull.join();
  return {c, trainer.interrupted()};
}

TEST(A3C, AnInterruptedRoundsRunStopsAtARoundBoundary) {
  // A round that has begun completes, so every worker has made the same number of updates.
  const std::string dir = temp_dir();
  A3CConfig cfg = small_config(100000, dir);
  cfg.workers = 3;
  cfg.update_order = "rounds";
  const InterruptedRun run = train_until_interrupted(cfg);
  const TrainCounters& c = run.counters;
  EXPECT_TRUE(run.interrupted);
  EXPECT_GT(c.updates, 0);
  EXPECT_EQ(c.updates % 3, 0) << c.updates;
  const std::vector<int64_t> per_worker = load_training_checkpoint(dir + "/policy.pt").worker_updates;
  EXPECT_EQ(per_worker, std::vector<int64_t>(3, c.updates / 3));
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, AnUnusableRunDirectoryStopsTheRunBeforeItTrains) {
  const std::string dir = temp_dir(), file = dir + "/taken";
  std::ofstream(file) << "not a directory\n";
  A3CTrainer trainer(small_config(5, file + "/run"), fresh_bundle(1), nullptr);
  try {
    trainer.train(scripted_envs());
    FAIL() << "a run directory under a file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file + "/run"), std::string::npos) << e.what();
  }
  EXPECT_EQ(trainer.bundle().counters.env_steps, 0);
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, RolloutReplaysLearnTheTaskFromFewerEnvSteps) {
  // A quarter of the env steps the A3C test above needs, each rollout learned from four times
  // (one A3C pass, three PPO-clipped replays); replays add updates, not env steps.
  PolicyBundle b = fresh_bundle(1);
  A3CConfig cfg = small_config(30, "");
  cfg.lr = 3e-3;
  cfg.rollout_epochs = 4;
  A3CTrainer trainer(cfg, b, nullptr);
  TrainCounters c = trainer.train(scripted_envs());
  EXPECT_EQ(c.updates, 30);
  EXPECT_EQ(c.env_steps, 30 * 4 * 8);
  PolicyBundle trained = trainer.bundle();
  EXPECT_GT(greedy_accuracy(trained), 0.9);
}

TEST(A3C, ResumedRunEqualsAnUninterruptedOne) {
  const std::string a_dir = temp_dir(), b_dir = temp_dir();
  {
    A3CTrainer uninterrupted(small_config(10, a_dir), fresh_bundle(2), nullptr);
    uninterrupted.train(scripted_envs());
  }
  {
    A3CTrainer first_half(small_config(5, b_dir), fresh_bundle(2), nullptr);
    first_half.train(scripted_envs());
  }
  A3CTrainer second_half(small_config(10, b_dir), fresh_bundle(77), nullptr);  // weights come from the checkpoint
  TrainCounters c = second_half.train(scripted_envs());
  EXPECT_EQ(c.updates, 10);
  PolicyBundle a = load_policy_checkpoint(a_dir + "/policy.pt");
  PolicyBundle b = load_policy_checkpoint(b_dir + "/policy.pt");
  expect_same_weights(a, b);
  EXPECT_EQ(a.counters.env_steps, b.counters.env_steps);
  std::system(("rm -rf " + a_dir + " " + b_dir).c_str());
}

// Records the seeds its envs are reset with.
class SeedRecordingEnvs : public testing::ScriptedEnvBatch {
 public:
  explicit SeedRecordingEnvs(std::vector<uint64_t>* seeds) : ScriptedEnvBatch(8, kFrame), seeds_(seeds) {}
  const std::vector<StepResult>& reset(uint64_t seed) override {
    seeds_->push_back(seed);
    return ScriptedEnvBatch::reset(seed);
  }

 private:
  std::vector<uint64_t>* seeds_;
};

// A run that ended at its budget inside a segment (7 updates, segments of 5) and is then extended
// goes on with new env streams, not the segment's start again: those layouts were learned on.
TEST(A3C, ExtendingARunFromInsideASegmentDrawsNewEnvs) {
  const std::string dir = temp_dir();
  std::vector<uint64_t> seeds;
  auto recording = [&](int) { return std::make_unique<SeedRecordingEnvs>(&seeds); };
  A3CTrainer(small_config(7, dir), fresh_bundle(2), nullptr).train(recording);
  ASSERT_EQ(seeds.size(), 2u);  // segment 0 at update 0, segment 1 at update 5
  A3CTrainer(small_config(10, dir), fresh_bundle(2), nullptr).train(recording);
  ASSERT_GE(seeds.size(), 3u);  // updates 7..9, the rest of segment 1 (then segment 2's, before the budget check)
  EXPECT_NE(seeds[2], seeds[1]);
  EXPECT_NE(seeds[2], seeds[0]);
  std::system(("rm -rf " + dir).c_str());
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> csv_fields(const std::string& line) {
  std::vector<double> v;
  std::istringstream row(line);
  for (std::string f; std::getline(row, f, ',');) v.push_back(std::stod(f));
  return v;
}

TEST(A3C, TrainLogRecordsThePolicyEntropyAndUpgradesAnOldHeader) {
  const std::string dir = temp_dir(), log = dir + "/train_log.csv";
  const std::string old_header = "wall_s,env_steps,updates,episodes,mean_reward,train_accuracy,steps_per_s";
  const std::string header = old_header + ",policy_entropy";
  {
    A3CTrainer first(small_config(5, dir), fresh_bundle(6), nullptr);
    first.train(scripted_envs());
  }
  std::vector<std::string> lines = read_lines(log);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0], header);
  const std::vector<double> last = csv_fields(lines.back());
  ASSERT_EQ(last.size(), 8u) << lines.back();
  // Three actions and a near-uniform initial policy: the entropy sits just under ln 3.
  EXPECT_GT(last[7], 0.9);
  EXPECT_LE(last[7], std::log(3.0) + 1e-6);

  // A log from before the column: rows keep their seven fields, the header gains the name.
  {
    std::ofstream out(log, std::ios::trunc);
    out << old_header << "\n1.00,160,5,160,0.2000,0.3000,160.0\n";
  }
  A3CTrainer second(small_config(10, dir), fresh_bundle(7), nullptr);
  second.train(scripted_envs());
  lines = read_lines(log);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], header);
  EXPECT_EQ(lines[1], "1.00,160,5,160,0.2000,0.3000,160.0");
  EXPECT_EQ(csv_fields(lines.back()).size(), 8u) << lines.back();
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, ResumeDropsLogRowsLoggedPastTheCheckpoint) {
  const std::string dir = temp_dir(), log = dir + "/train_log.csv";
  {
    A3CTrainer first(small_config(5, dir), fresh_bundle(6), nullptr);
    first.train(scripted_envs());  // checkpoint at 160 steps
  }
  // Rows a run logged after its last checkpoint before it was killed: those steps are trained
  // again on resume, so they must not stay in the log beside the new ones.
  const std::string lost_a = "91.00,288,9,300,0.1000,0.2000,100.0,1.0000";
  const std::string lost_b = "92.00,416,13,400,0.1000,0.2000,100.0,1.0000";
  const std::string cut_short = "93.00,4";  // a row the kill cut off mid-write: no newline
  {
    std::ofstream out(log, std::ios::app);
    out << lost_a << "\n" << lost_b << "\n" << cut_short;
  }
  A3CTrainer second(small_config(10, dir), fresh_bundle(6), nullptr);
  second.train(scripted_envs());
  const std::vector<std::string> lines = read_lines(log);
  ASSERT_GE(lines.size(), 3u);
  double previous_steps = -1;
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_NE(lines[i], lost_a);
    EXPECT_NE(lines[i], lost_b);
    EXPECT_EQ(lines[i].find(cut_short), std::string::npos) << lines[i];
    const std::vector<double> row = csv_fields(lines[i]);
    ASSERT_GE(row.size(), 2u) << lines[i];
    EXPECT_GE(row[1], previous_steps) << "env steps go back at row " << i << ": " << lines[i];
    previous_steps = row[1];
  }
  EXPECT_EQ(previous_steps, 320.0);
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, LinearScheduleAnnealsTheRateToZeroAtTheLastStep) {
  A3CConfig c = small_config(100, "");
  c.lr = 1e-3;
  EXPECT_DOUBLE_EQ(learning_rate_at(c, c.total_steps / 2), 1e-3);  // constant by default
  c.lr_schedule = "linear";
  EXPECT_DOUBLE_EQ(learning_rate_at(c, 0), 1e-3);
  EXPECT_DOUBLE_EQ(learning_rate_at(c, c.total_steps / 4), 0.75e-3);
  EXPECT_DOUBLE_EQ(learning_rate_at(c, c.total_steps), 0.0);
  EXPECT_DOUBLE_EQ(learning_rate_at(c, c.total_steps * 2), 0.0);  // past the end: no negative rate
}

// Resuming with another --lr uses it (the archive's own rate would otherwise come back with
// Adam's state): a vanishing rate leaves the checkpoint's weights where they were.
TEST(A3C, ResumeTrainsAtThisRunsLearningRate) {
  const std::string dir = temp_dir();
  {
    A3CTrainer first(small_config(5, dir), fresh_bundle(6), nullptr);
    first.train(scripted_envs());
  }
  const PolicyBundle before = load_policy_checkpoint(dir + "/policy.pt");
  A3CConfig slow = small_config(10, dir);
  slow.lr = 1e-12;
  A3CTrainer second(slow, fresh_bundle(7), nullptr);
  EXPECT_EQ(second.train(scripted_envs()).updates, 10);
  const PolicyBundle after = load_policy_checkpoint(dir + "/policy.pt");
  auto pa = before.net->parameters(), pb = after.net->parameters();
  double moved = 0;
  for (size_t i = 0; i < pa.size(); ++i) moved = std::max(moved, (pa[i] - pb[i]).abs().max().item<double>());
  EXPECT_LT(moved, 1e-8) << "5 updates at lr 1e-12 moved a weight by " << moved;
  std::system(("rm -rf " + dir).c_str());
}

// A warm start takes the weights and nothing else: the new run counts its own steps and updates.
TEST(A3C, WarmStartCopiesWeightsWithFreshCounters) {
  const std::string from_dir = temp_dir(), to_dir = temp_dir();
  {
    A3CTrainer first(small_config(5, from_dir), fresh_bundle(8), nullptr);
    first.train(scripted_envs());
  }
  const PolicyBundle trained = load_policy_checkpoint(from_dir + "/policy.pt");
  PolicyBundle b = fresh_bundle(9);
  EXPECT_EQ(warm_start_policy(b, from_dir + "/policy.pt"), trained.counters.env_steps);
  auto pa = trained.net->parameters(), pb = b.net->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
  EXPECT_EQ(b.counters.env_steps, 0);

  A3CTrainer second(small_config(3, to_dir), b, nullptr);
  EXPECT_EQ(second.train(scripted_envs()).updates, 3);  // not 5 + 3

  PolicyBundle other = fresh_bundle(9);
  PolicyConfig pc = other.net->config();
  pc.hidden = 32;
  other.net = make_policy(pc);
  try {
    warm_start_policy(other, from_dir + "/policy.pt");
    FAIL() << "a policy of another shape was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(from_dir), std::string::npos) << what;
    EXPECT_NE(what.find("\"hidden\":32"), std::string::npos) << what;
  }
  PolicyBundle renamed = fresh_bundle(9);
  std::vector<std::string> words = renamed.vocab.words();
  words.back() = "zebra";
  renamed.vocab = Vocabulary::from_words(words);
  EXPECT_THROW(warm_start_policy(renamed, from_dir + "/policy.pt"), std::invalid_argument);
  std::system(("rm -rf " + from_dir + " " + to_dir).c_str());
}

// An interrupt stops every worker after its current update; the checkpoint then holds exactly the
// updates that were applied, and rerunning finishes the run.
TEST(A3C, InterruptStopsEarlyWithACheckpointThatResumes) {
  const std::string dir = temp_dir();
  const A3CConfig cfg = small_config(100000, dir);
  const InterruptedRun run = train_until_interrupted(cfg);
  const TrainCounters& c = run.counters;
  EXPECT_TRUE(run.interrupted);
  EXPECT_GT(c.updates, 0);
  EXPECT_LT(c.env_steps, cfg.total_steps);
  EXPECT_EQ(c.env_steps, c.updates * cfg.rollout * cfg.envs_per_worker);
  const PolicyBundle saved = load_policy_checkpoint(dir + "/policy.pt");
  EXPECT_EQ(saved.counters.updates, c.updates);
  EXPECT_EQ(saved.counters.env_steps, c.env_steps);

  A3CConfig rest = small_config(static_cast<int>(c.updates) + 3, dir);
  A3CTrainer second(rest, fresh_bundle(5), nullptr);
  EXPECT_EQ(second.train(scripted_envs()).updates, c.updates + 3);
  EXPECT_FALSE(second.interrupted());
  std::system(("rm -rf " + dir).c_str());
}

// A resume with another worker count goes on from the next segment: no worker repeats the env
// seeds of a segment the run has been through.
TEST(A3C, ResumeWithMoreWorkersStartsThemAtTheNextSegment) {
  const std::string dir = temp_dir();
  A3CConfig one = small_config(7, dir);  // segments of 5 updates: the run ends 2 into its second
  A3CTrainer first(one, fresh_bundle(1), nullptr);
  first.train(scripted_envs());
  EXPECT_EQ(load_training_checkpoint(dir + "/policy.pt").worker_updates, std::vector<int64_t>({7}));
  A3CConfig two = small_config(11, dir);
  two.workers = 2;
  two.update_order = "rounds";
  A3CTrainer second(two, fresh_bundle(1), nullptr);
  EXPECT_EQ(second.train(scripted_envs()).updates, 11);
  // Both from update 10 (the third segment), two updates each.
  EXPECT_EQ(load_training_checkpoint(dir + "/policy.pt").worker_updates, std::vector<int64_t>({12, 12}));
  std::system(("rm -rf " + dir).c_str());
}

// Envs that fail (a server gone, say) after a number of steps.
class FailingEnvBatch : public testing::ScriptedEnvBatch {
 public:
  explicit FailingEnvBatch(long fail_at) : ScriptedEnvBatch(8, kFrame), fail_at_(fail_at) {}
  const std::vector<StepResult>& step(const std::vector<int>& actions) override {
    if (steps() >= fail_at_) throw std::runtime_error("env lost");
    return ScriptedEnvBatch::step(actions);
  }

 private:
  long fail_at_;
};

// A worker's error ends the run with that error, and the updates applied before it are kept.
TEST(A3C, AWorkerFailureKeepsTheUpdatesAppliedBeforeIt) {
  const std::string dir = temp_dir();
  A3CConfig cfg = small_config(1000, dir);  // segments of 5 updates: none reached before the error
  cfg.segment_updates = 100;
  A3CTrainer trainer(cfg, fresh_bundle(1), nullptr);
  try {
    trainer.train([](int) { return std::make_unique<FailingEnvBatch>(4 * 7); });  // 7 rollouts of 4 steps
    ADD_FAILURE() << "the run ended without the env's error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "env lost");
  }
  const PolicyBundle saved = load_policy_checkpoint(dir + "/policy.pt");
  EXPECT_EQ(saved.counters.updates, 7);
  EXPECT_EQ(saved.counters.env_steps, 7 * cfg.rollout * cfg.envs_per_worker);
  std::system(("rm -rf " + dir).c_str());
}

// The target head learns from its own loss alone: the env's rewards say nothing about it, and
// the greedy policy never reads it. With replays, each pass learns it again from the labels kept:
// 20 rollouts teach it with one replay each, and not without (so the replays' loss is what did).
TEST(A3C, TheTargetHeadLearnsTheSlotTheGroundTruthNames) {
  auto trained_accuracy = [](int rollouts, int epochs) {
    PolicyBundle b = fresh_bundle(11, 3);
    A3CConfig cfg = small_config(rollouts, "");
    cfg.lr = 3e-3;
    cfg.target_coef = 1.0;
    cfg.rollout_epochs = epochs;
    A3CTrainer trainer(cfg, b, nullptr);
    trainer.train(scripted_envs_with_truth());
    PolicyBundle trained = trainer.bundle();
    return target_head_accuracy(trained);
  };
  PolicyBundle untrained = fresh_bundle(11, 3);
  EXPECT_LT(target_head_accuracy(untrained), 0.7);
  EXPECT_GT(trained_accuracy(200, 1), 0.95);
  EXPECT_LT(trained_accuracy(20, 1), 0.7);
  EXPECT_GT(trained_accuracy(20, 2), 0.95);
}

TEST(A3C, TheTargetHeadNeedsAHeadAndGroundTruth) {
  A3CConfig cfg = small_config(2, "");
  cfg.target_coef = 0.5;
  try {
    A3CTrainer t(cfg, fresh_bundle(1), nullptr);
    FAIL() << "a target loss for a policy without a target head was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target_coef = 0.5"), std::string::npos) << e.what();
  }
  A3CTrainer trainer(cfg, fresh_bundle(1, 3), nullptr);
  try {
    trainer.train(scripted_envs());  // results without ground truth
    FAIL() << "a target head trained on envs without ground truth";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds 0 objects where the head names 3 slots"), std::string::npos)
        << e.what();
  }
  cfg.target_coef = -1;
  EXPECT_THROW(A3CTrainer(cfg, fresh_bundle(1, 3), nullptr), std::invalid_argument);
}

// A policy without a target head starts one that has it: every shared weight copied, the head
// left as initialised; the other way round is another architecture.
TEST(A3C, WarmStartAddsATargetHead) {
  const std::string dir = temp_dir();
  save_training_checkpoint(dir + "/plain.pt", fresh_bundle(8), nullptr, "", {});
  const PolicyBundle plain = load_policy_checkpoint(dir + "/plain.pt");
  PolicyBundle headed = fresh_bundle(9, 3);
  const PolicyBundle untouched = fresh_bundle(9, 3);
  warm_start_policy(headed, dir + "/plain.pt");
  auto from = plain.net->named_parameters();
  auto initial = untouched.net->named_parameters();
  int shared = 0;
  for (const auto& p : headed.net->named_parameters()) {
    if (const at::Tensor* q = from.find(p.key())) {
      EXPECT_TRUE(torch::equal(p.value(), *q)) << p.key();
      ++shared;
    } else {
      EXPECT_EQ(p.key().rfind("target.", 0), 0u) << p.key();
      EXPECT_TRUE(torch::equal(p.value(), *initial.find(p.key()))) << p.key();
    }
  }
  EXPECT_EQ(shared, static_cast<int>(from.size()));
  save_training_checkpoint(dir + "/headed.pt", headed, nullptr, "", {});
  PolicyBundle back = fresh_bundle(9);
  try {
    warm_start_policy(back, dir + "/headed.pt");
    FAIL() << "a policy with a target head warm-started one without";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"target_slots\":3"), std::string::npos) << e.what();
  }
  std::system(("rm -rf " + dir).c_str());
}

TEST(A3C, BadCheckpointsAndConfigsGiveClearErrors) {
  try {
    load_policy_checkpoint("/nonexistent/policy.pt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/policy.pt"), std::string::npos);
  }
  const std::string dir = temp_dir();
  std::FILE* f = std::fopen((dir + "/policy.pt").c_str(), "w");
  std::fputs("not a checkpoint", f);
  std::fclose(f);
  EXPECT_THROW(load_policy_checkpoint(dir + "/policy.pt"), std::runtime_error);
  // A file whose vocabulary is not its policy's (hand-assembled, or damaged) is refused.
  PolicyBundle mismatched = fresh_bundle(1);
  mismatched.vocab = Vocabulary::from_words({"only"});
  save_training_checkpoint(dir + "/mismatched.pt", mismatched, nullptr, "", {});
  try {
    load_policy_checkpoint(dir + "/mismatched.pt");
    FAIL() << "a checkpoint with a 2-entry vocabulary for a larger embedding was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("its vocabulary has 2 entries where its policy config says " +
                                         std::to_string(fresh_bundle(1).vocab.size())),
              std::string::npos)
        << e.what();
  }
  A3CConfig bad = small_config(1, "");
  bad.gamma = 1.5;
  EXPECT_THROW(A3CTrainer(bad, fresh_bundle(1), nullptr), std::invalid_argument);
  A3CConfig bad_schedule = small_config(1, "");
  bad_schedule.lr_schedule = "cosine";
  try {
    A3CTrainer t(bad_schedule, fresh_bundle(1), nullptr);
    FAIL() << "an unknown lr schedule was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cosine"), std::string::npos) << e.what();
  }
  A3CConfig bad_epochs = small_config(1, "");
  bad_epochs.rollout_epochs = 0;
  try {
    A3CTrainer t(bad_epochs, fresh_bundle(1), nullptr);
    FAIL() << "zero passes over a rollout were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rollout_epochs = 0"), std::string::npos) << e.what();
  }
  PolicyBundle latent = fresh_bundle(1);
  PolicyConfig pc = latent.net->config();
  pc.encoder = "draw";
  latent.net = make_policy(pc);
  EXPECT_THROW(A3CTrainer(small_config(1, ""), latent, nullptr), std::invalid_argument);  // no encoder
  std::system(("rm -rf " + dir).c_str());
}

}  // namespace
}  // namespace langground::trainer
