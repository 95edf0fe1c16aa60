// train-policy and eval end to end through the client SDK: an embedded server (loopback only) on
// a domain of this test run's own, the A3C-GA policy trained for a few rollouts, resumed, then
// evaluated greedily. What a run directory must hold afterwards is what eval, report and a
// resumed run read back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "langground/embedded_server.h"
#include "tests/integration/test_domain.h"
#include "tests/trainer/embedded_client.h"
#include "tests/trainer/test_dirs.h"
#include "tests/trainer/tiny_model.h"
#include "trainer/checkpoint.h"
#include "trainer/connection.h"
#include "trainer/latent_model.h"
#include "trainer/policy/policy_checkpoint.h"
#include "trainer/policy/policy_net.h"
#include "trainer/policy/policy_runs.h"
#include "trainer/policy/run_lock.h"
#include "trainer/policy/run_record.h"
#include "trainer/policy/train_log.h"

namespace langground::trainer {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

// A server on a private loopback domain that takes scenario edits (the trainer's embedded one
// serves its scenarios read-only), with a client that has found it.
EmbeddedServerOptions editable_server_options() {
  EmbeddedServerOptions so;
  so.domain = ::langground::testing::private_domain();
  so.workers = 2;
  so.allow_edit = true;
  return so;
}
ClientOptions client_on(int domain) {
  ClientOptions co;
  co.domain = domain;
  return co;
}
struct EditableServer {
  EmbeddedServerOptions options = editable_server_options();
  EmbeddedServer server{options};
  Client client{client_on(options.domain)};
  EditableServer() { client.wait_for_servers(1, std::chrono::seconds(20)); }
};

// An A3C-GA run on Easy small enough for a test: 2 envs per worker, one thread each.
TrainPolicyOptions tiny_conv_run(const std::string& out_dir, int workers) {
  TrainPolicyOptions o;
  o.encoder = "conv";
  o.difficulty = "easy";
  o.out_dir = out_dir;
  o.workers = workers;
  o.envs_per_worker = 2;
  o.threads_per_worker = 1;
  return o;
}

// What a run gets for the settings left unset (the CLI's "auto"), and that a set one wins.
TEST(TrainPolicyOptions, UnsetRateAndEnvsFollowTheEncoder) {
  TrainPolicyOptions o;
  o.encoder = "draw";
  EXPECT_DOUBLE_EQ(a3c_config(o).lr, 1e-3);
  EXPECT_EQ(a3c_config(o).envs_per_worker, 16);
  o.encoder = "vae";
  EXPECT_EQ(a3c_config(o).envs_per_worker, 16);
  o.encoder = "conv";
  EXPECT_DOUBLE_EQ(a3c_config(o).lr, 1e-4);
  EXPECT_EQ(a3c_config(o).envs_per_worker, 8);
  o.optimizer = "sgd";
  EXPECT_DOUBLE_EQ(a3c_config(o).lr, 1e-3);  // the seed's SGD rate
  o.lr = 3e-4;
  o.envs_per_worker = 4;
  EXPECT_DOUBLE_EQ(a3c_config(o).lr, 3e-4);
  EXPECT_EQ(a3c_config(o).envs_per_worker, 4);
}

TEST(TrainPolicySdk, TrainsResumesAndEvaluatesThroughTheSdk) {
  testing::TempDir tmp;
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();

  TrainPolicyOptions o = tiny_conv_run(tmp.path + "/conv", 2);
  o.total_steps = 160;  // two rollouts of 20 steps on 2 envs per worker
  o.seed = 3;
  o.living_reward = -0.01;
  o.log_every_s = 0.2;
  o.label = "A3C-GA, test";
  {
    // Bad A3C settings are refused before the run directory is made.
    TrainPolicyOptions bad = o;
    bad.rollout = 0;
    EXPECT_THROW(train_policy(*client, bad), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  }
  ASSERT_TRUE(train_policy(*client, o));
  nlohmann::json run = read_json(o.out_dir + "/run.json");
  EXPECT_EQ(run.at("label"), "A3C-GA, test");
  EXPECT_EQ(run.at("encoder_fingerprint"), "");  // only a latent policy's encoder has one
  EXPECT_EQ(run.at("env_steps"), 160);
  EXPECT_EQ(run.at("difficulty"), "easy");
  EXPECT_DOUBLE_EQ(run.at("living_reward").get<double>(), -0.01);  // an env setting, so not in config.json
  const nlohmann::json config = read_json(o.out_dir + "/config.json");
  EXPECT_EQ(config.at("a3c").at("envs_per_worker"), 2);
  EXPECT_EQ(config.at("a3c").at("seed"), 3);
  EXPECT_DOUBLE_EQ(config.at("a3c").at("lr").get<double>(), 1e-4);  // no --lr: the conv baseline's Adam rate
  EXPECT_EQ(config.at("policy").at("encoder"), "conv");
  EXPECT_EQ(load_policy_checkpoint(o.out_dir + "/policy.pt").counters.env_steps, 160);

  // The same command with a larger budget resumes: the counters go on, the log is appended to,
  // the label stays without --label.
  o.total_steps = 320;
  o.label.clear();
  ASSERT_TRUE(train_policy(*client, o));
  run = read_json(o.out_dir + "/run.json");
  EXPECT_EQ(run.at("env_steps"), 320);
  EXPECT_EQ(run.at("label"), "A3C-GA, test");

  // A resume on another task is refused before it trains, and the run is left as it was.
  o.difficulty = "medium";
  o.total_steps = 480;
  try {
    train_policy(*client, o);
    ADD_FAILURE() << "a resume on Medium of an Easy run was accepted";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("--difficulty 'medium' (the run has 'easy')"), std::string::npos)
        << err.what();
  }
  o.difficulty = "easy";
  EXPECT_EQ(read_json(o.out_dir + "/run.json").at("env_steps"), 320);
  {
    const RunDirLock busy(o.out_dir);  // another process training in it
    try {
      train_policy(*client, o);
      ADD_FAILURE() << "a run directory in use was trained in";
    } catch (const std::runtime_error& err) {
      EXPECT_NE(std::string(err.what()).find("is in use"), std::string::npos) << err.what();
    }
  }
  EXPECT_EQ(load_policy_checkpoint(o.out_dir + "/policy.pt").counters.env_steps, 320);
  const PolicyBundle trained = load_policy_checkpoint(o.out_dir + "/policy.pt");
  EXPECT_EQ(trained.counters.env_steps, 320);
  EXPECT_EQ(trained.counters.updates, 8);  // 320 steps in rollouts of 20 steps on 2 envs
  const std::vector<TrainLogRow> log = read_train_log(o.out_dir + "/train_log.csv");
  ASSERT_GE(log.size(), 2u);
  for (size_t i = 1; i < log.size(); ++i) EXPECT_GE(log[i].env_steps, log[i - 1].env_steps) << "row " << i;
  EXPECT_EQ(log.back().env_steps, 320);

  EvalOptions e;
  e.policy = o.out_dir + "/policy.pt";
  e.split = "test";
  e.episodes = 8;
  e.envs = 4;
  e.out = o.out_dir + "/eval-easy-zsl.json";
  const EvalResult r = evaluate_policy(*client, e);
  EXPECT_EQ(r.episodes, 8);
  EXPECT_EQ(r.successes + r.wrong_object + r.timeouts, 8);
  EXPECT_EQ(read_json(e.out).at("episodes"), 8);

  // The run's own cell keeps a longer result: a 4-episode evaluation (for videos, say) leaves it.
  e.episodes = 4;
  e.keep_longer_result = true;
  EXPECT_EQ(evaluate_policy(*client, e).episodes, 4);
  EXPECT_EQ(read_json(e.out).at("episodes"), 8);
  e.keep_longer_result = false;  // an explicit --out is written whatever it held
  evaluate_policy(*client, e);
  EXPECT_EQ(read_json(e.out).at("episodes"), 4);
  // A result names the checkpoint it evaluated, and a longer one of another checkpoint (the run
  // has trained on since) does not hold the cell.
  nlohmann::json stale = read_json(e.out);
  EXPECT_EQ(stale.at("policy_fingerprint"), file_fingerprint(e.policy));
  EXPECT_EQ(stale.at("policy_env_steps"), 320);
  // ... and what it was evaluated on, which report holds against the run and the file's name.
  EXPECT_EQ(stale.at("difficulty"), "easy");
  EXPECT_EQ(stale.at("split"), "test");
  EXPECT_EQ(stale.at("scenario"), "benchmark");
  EXPECT_EQ(stale.at("envs"), 4);
  EXPECT_EQ(stale.at("seed"), e.seed);
  stale["episodes"] = 1000;
  stale["policy_fingerprint"] = "0123456789abcdef";
  std::ofstream(e.out) << stale.dump();
  e.keep_longer_result = true;
  evaluate_policy(*client, e);
  EXPECT_EQ(read_json(e.out).at("episodes"), 4);

  // Bad settings are named before anything runs.
  auto eval_error = [&](const EvalOptions& bad) -> std::string {
    try {
      evaluate_policy(*client, bad);
    } catch (const std::invalid_argument& err) {
      return err.what();
    }
    return "";
  };
  EvalOptions bad = e;
  bad.envs = 0;
  EXPECT_NE(eval_error(bad).find("--envs 0"), std::string::npos) << eval_error(bad);
  bad = e;
  bad.videos = 2;  // videos are env 0's episodes: 4 episodes over 4 envs give it one
  EXPECT_NE(eval_error(bad).find("--videos 2"), std::string::npos) << eval_error(bad);
  EXPECT_NE(eval_error(bad).find("runs 1"), std::string::npos) << eval_error(bad);
  bad = e;
  bad.agent = "oracle";  // its result would land in the policy's run directory
  EXPECT_NE(eval_error(bad).find("--policy " + e.policy), std::string::npos) << eval_error(bad);
  EXPECT_EQ(read_json(e.out).at("episodes"), 4);

  e.split = "validation";
  try {
    evaluate_policy(*client, e);
    FAIL() << "an unknown split was accepted";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("validation"), std::string::npos) << err.what();
  }

  // The conv policy's time embedding is sized to the scenario's episodes: the benchmark's 30
  // steps, 40 on a scenario edited to run longer, where the 30-step policy is not evaluated. The
  // edit needs a server that takes them (the trainer's embedded one serves its scenarios read-only).
  EXPECT_EQ(read_json(o.out_dir + "/config.json").at("policy").at("max_steps"), 30);
  EditableServer editable;
  Client& editor = editable.client;
  editor.create_scenario("long-episodes");
  editor.set_scenario("long-episodes", {{"episode.max_steps", "40"}});
  e.split = "train";
  e.scenario = "long-episodes";
  e.out.clear();
  try {
    evaluate_policy(editor, e);
    ADD_FAILURE() << "a 30-step policy was evaluated on 40-step episodes";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("time embedding for episodes of 30 steps; the scenario 'long-episodes' runs 40"),
              std::string::npos)
        << err.what();
  }
  // A second server whose own edit of the scenario runs 50 steps: the workers' envs spread over
  // both, so the embedding covers the longer. It has the less room, so the server an env goes to
  // by default (the one with the most) is the 40-step one.
  EmbeddedServerOptions smaller = editable.options;
  smaller.max_envs = 16;
  EmbeddedServer other(smaller);
  editor.wait_for_servers(2, std::chrono::seconds(20));
  editor.create_scenario("long-episodes", "benchmark", other.id());
  editor.set_scenario("long-episodes", {{"episode.max_steps", "50"}}, other.id());
  TrainPolicyOptions longer = o;
  longer.out_dir = tmp.path + "/conv-long";
  longer.scenario = "long-episodes";
  longer.total_steps = 80;
  ASSERT_TRUE(train_policy(editor, longer));
  EXPECT_EQ(read_json(longer.out_dir + "/config.json").at("policy").at("max_steps"), 50);
  // Started from it on the benchmark's 30-step episodes, a run keeps the 50 rows (20 unused).
  TrainPolicyOptions warm = o;
  warm.out_dir = tmp.path + "/conv-warm";
  warm.init_policy = longer.out_dir + "/policy.pt";
  warm.total_steps = 80;
  ASSERT_TRUE(train_policy(*client, warm));
  EXPECT_EQ(read_json(warm.out_dir + "/config.json").at("policy").at("max_steps"), 50);
}

// --target-coef sizes the target head to the scenario's layouts (Easy: five objects) and trains it
// on the env's ground truth; a resume without it keeps the head, so the architecture still matches.
TEST(TrainPolicySdk, TheTargetHeadIsSizedToTheLayoutAndKeptOnResume) {
  testing::TempDir tmp;
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();
  TrainPolicyOptions o = tiny_conv_run(tmp.path + "/conv-target", 1);
  o.total_steps = 40;
  o.target_coef = 0.5;
  ASSERT_TRUE(train_policy(*client, o));
  EXPECT_EQ(read_json(o.out_dir + "/config.json").at("policy").at("target_slots"), 5);
  EXPECT_DOUBLE_EQ(read_json(o.out_dir + "/config.json").at("a3c").at("target_coef").get<double>(), 0.5);
  o.target_coef = 0;
  o.total_steps = 80;
  ASSERT_TRUE(train_policy(*client, o));
  EXPECT_EQ(load_policy_checkpoint(o.out_dir + "/policy.pt").net->config().target_slots, 5);
  EXPECT_EQ(load_policy_checkpoint(o.out_dir + "/policy.pt").counters.env_steps, 80);
  // A run without a head cannot gain one on a resume: refused with the way to do it, before the
  // run's checkpoint is touched.
  TrainPolicyOptions plain = tiny_conv_run(tmp.path + "/conv-plain", 1);
  plain.total_steps = 40;
  ASSERT_TRUE(train_policy(*client, plain));
  plain.total_steps = 80;
  plain.target_coef = 0.5;
  try {
    train_policy(*client, plain);
    ADD_FAILURE() << "a resume added a target head";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("has no target head, and a resume cannot add one; start a new --out with "
                                           "--init-policy " + plain.out_dir + "/policy.pt"),
              std::string::npos)
        << err.what();
  }
  EXPECT_EQ(load_policy_checkpoint(plain.out_dir + "/policy.pt").counters.env_steps, 40);
}

// Layouts of another size than the head's: a layout of one object has nothing for a head to tell
// apart (refused, naming the flag), and a five-slot head evaluated on three-object layouts is not
// scored (its slots do not number those objects), while the policy itself still is.
TEST(TrainPolicySdk, TheTargetHeadNeedsLayoutsOfItsSize) {
  testing::TempDir tmp;
  EditableServer editable;
  Client& editor = editable.client;
  editor.create_scenario("one-object");
  editor.set_scenario("one-object", {{"layouts.easy.object_count", "1"}, {"layouts.easy.slot_y", "[512]"}});
  editor.create_scenario("three-objects");
  editor.set_scenario("three-objects",
                      {{"layouts.easy.object_count", "3"}, {"layouts.easy.slot_y", "[448, 512, 576]"}});
  TrainPolicyOptions lone = tiny_conv_run(tmp.path + "/one-object", 1);
  lone.scenario = "one-object";
  lone.total_steps = 40;
  lone.target_coef = 0.5;
  try {
    train_policy(editor, lone);
    ADD_FAILURE() << "a target head was trained on one-object layouts";
  } catch (const std::invalid_argument& err) {
    EXPECT_NE(std::string(err.what()).find("--target-coef: the scenario 'one-object' (easy) lays out 1 object(s); "
                                           "a target head needs at least 2"),
              std::string::npos)
        << err.what();
  }
  EXPECT_FALSE(std::filesystem::exists(lone.out_dir + "/policy.pt"));

  TrainPolicyOptions o = tiny_conv_run(tmp.path + "/five", 1);
  o.total_steps = 40;
  o.target_coef = 0.5;
  ASSERT_TRUE(train_policy(editor, o));
  EvalOptions e;
  e.policy = o.out_dir + "/policy.pt";
  e.episodes = 4;
  e.envs = 2;
  EXPECT_GE(evaluate_policy(editor, e).target_head_correct, 0);  // the benchmark's five: scored
  e.scenario = "three-objects";
  const EvalResult three = evaluate_policy(editor, e);
  EXPECT_EQ(three.episodes, 4);
  EXPECT_EQ(three.target_head_correct, -1);
}

// eval reads a latent policy's frames through the encoder checkpoint it names; one of another
// kind or size, or another file than the run recorded, is refused with both files named.
TEST(TrainPolicySdk, EvalRefusesAnEncoderThePolicyWasNotTrainedOn) {
  testing::TempDir tmp;
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();
  torch::manual_seed(5);
  const std::string draw = tmp.path + "/draw.pt", vae = tmp.path + "/vae.pt", other = tmp.path + "/draw2.pt";
  save_checkpoint(draw, *make_model(testing::tiny_config()), nullptr, TrainProgress{});
  save_checkpoint(vae, *make_model(testing::tiny_config("vae")), nullptr, TrainProgress{});
  save_checkpoint(other, *make_model(testing::tiny_config()), nullptr, TrainProgress{});
  PolicyBundle b;
  b.vocab = Vocabulary::from_instructions(train_instructions(""));  // the benchmark's
  PolicyConfig pc;
  pc.encoder = "draw";
  pc.vocab_size = b.vocab.size();
  pc.latent_dim = testing::tiny_config().steps * testing::tiny_config().z_per_step;
  b.net = make_policy(pc);
  const std::string run = tmp.path + "/run";
  std::filesystem::create_directories(run);
  auto eval_error = [&](const std::string& encoder_checkpoint) -> std::string {
    b.encoder_checkpoint = encoder_checkpoint;
    save_training_checkpoint(run + "/policy.pt", b, nullptr, "", {});
    EvalOptions e;
    e.policy = run + "/policy.pt";
    e.episodes = 2;
    e.envs = 2;
    try {
      evaluate_policy(*client, e);
    } catch (const std::invalid_argument& err) {
      return err.what();
    }
    return "";
  };
  EXPECT_NE(eval_error(vae).find("holds a 12-d vae model"), std::string::npos) << eval_error(vae);
  std::ofstream(run + "/run.json") << nlohmann::json{{"label", "beta-DRAW"}, {"encoder", "draw"},
                                                     {"encoder_checkpoint", draw}, {"difficulty", "easy"},
                                                     {"encoder_fingerprint", file_fingerprint(draw)}}
                                          .dump();
  const std::string moved = eval_error(other);  // the same kind and size, another file
  EXPECT_NE(moved.find("is not the one policy " + run + "/policy.pt was trained on"), std::string::npos) << moved;
  EXPECT_EQ(eval_error(draw), "");  // the recorded one evaluates
}

}  // namespace
}  // namespace langground::trainer
