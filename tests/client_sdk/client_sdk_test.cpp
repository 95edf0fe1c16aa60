// The SDK against an embedded server (same DDS path as a remote one, in this process).
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "langground/langground.h"
#include "server/sim/scenario.h"
#include "tests/integration/test_domain.h"

namespace langground {
namespace {

using namespace std::chrono_literals;

ClientOptions embedded_options() {
  ClientOptions o;
  o.domain = testing::private_domain();
  o.embedded_server = true;
  o.name = "sdk-test";
  return o;
}

TEST(ClientSdk, EmbeddedServerIsListedAndServesEpisodes) {
  Client client(embedded_options());
  ASSERT_NE(client.embedded_server_id(), 0u);
  auto servers = client.wait_for_servers(1, 10s);
  ASSERT_EQ(servers.size(), 1u);
  EXPECT_EQ(servers[0].id, client.embedded_server_id());
  EXPECT_EQ(servers[0].protocol_version, kProtocolVersion);

  EnvOptions eo;
  eo.width = 48;
  eo.height = 32;
  eo.seed = 9;
  Env env = client.make_env(eo);
  EXPECT_EQ(env.spec().width, 48);
  EXPECT_EQ(env.spec().num_actions, 3);
  EXPECT_EQ(env.spec().difficulty, "easy");
  const StepResult& first = env.reset();
  EXPECT_EQ(first.observation.rgb.size(), 48u * 32u * 3u);
  EXPECT_FALSE(first.observation.instruction.empty());
  EXPECT_EQ(first.observation.step, 0);
  EXPECT_EQ(first.info.episode, 1u);
  EXPECT_EQ(first.info.truth.objects.size(), 5u);
  const std::string instruction = first.observation.instruction;
  int steps = 0;
  bool done = false;
  while (!done) {
    const StepResult& r = env.step(2);
    ++steps;
    EXPECT_EQ(r.observation.step, steps);
    EXPECT_EQ(r.observation.instruction, instruction);
    done = r.done();
    ASSERT_LE(steps, env.spec().max_steps);
  }
  // Same seed, same episode.
  const std::vector<uint8_t> frame_a = env.reset(123).observation.rgb;
  const std::vector<uint8_t> frame_b = env.reset(123).observation.rgb;
  EXPECT_EQ(frame_a, frame_b);
}

TEST(ClientSdk, TheEmbeddedServerOffersTheScenariosOfItsDirectory) {
  struct ScenarioDir {
    std::string path;
    ScenarioDir() {
      char tmpl[] = "/tmp/langground-sdk-scenarios-XXXXXX";
      if (!::mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
      path = tmpl;
    }
    ~ScenarioDir() { std::filesystem::remove_all(path); }
  } dir;
  // A copy of the benchmark under its own name, with longer episodes to tell it apart.
  sim::Scenario longer = sim::benchmark_scenario();
  longer.name = "long-episodes";
  longer.max_steps = 45;
  std::ofstream(dir.path + "/long-episodes.json") << sim::scenario_to_json(longer);
  ClientOptions o = embedded_options();
  o.embedded_scenario_dir = dir.path;
  Client client(o);
  std::set<std::string> names;
  for (const ScenarioInfo& info : client.list_scenarios()) names.insert(info.name);
  EXPECT_EQ(names, (std::set<std::string>{"benchmark", "long-episodes"}));
  EnvOptions eo;
  eo.scenario = "long-episodes";
  eo.width = 32;
  eo.height = 24;
  Env env = client.make_env(eo);
  EXPECT_EQ(env.spec().scenario, "long-episodes");
  EXPECT_EQ(env.spec().max_steps, 45);
  EXPECT_EQ(client.make_env(EnvOptions{}).spec().max_steps, 30) << "the benchmark stays as it is";
}

TEST(ClientSdk, ServerErrorsCarryTheServersMessage) {
  Client client(embedded_options());
  EnvOptions eo;
  eo.width = 100000;
  eo.height = 100000;
  try {
    client.make_env(eo);
    FAIL() << "absurd size accepted";
  } catch (const ServerError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(e.server_message().find("100000x100000"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(e.server_message()), std::string::npos);
  }
  Env env = client.make_env(EnvOptions{});
  env.reset();
  try {
    env.step(3);
    FAIL() << "action 3 accepted";
  } catch (const ServerError& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidAction);
    EXPECT_NE(std::string(e.what()).find("action 3"), std::string::npos) << e.what();
  }
  EXPECT_EQ(env.step(0).observation.step, 1) << "the env still works";
}

TEST(ClientSdk, TimeoutsSayWhatWasAwaitedAndWhere) {
  ClientOptions o;
  o.domain = testing::private_domain(1);  // nobody serves here
  Client client(o);
  try {
    client.wait_for_servers(1, 300ms);
    FAIL() << "found a server on an empty domain";
  } catch (const TimeoutError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("300 ms"), std::string::npos) << m;
    EXPECT_NE(m.find("domain " + std::to_string(o.domain)), std::string::npos) << m;
  }
  EXPECT_TRUE(client.servers().empty());
}

TEST(ClientSdk, VectorEnvStepsAllEnvsAndAutoresets) {
  Client client(embedded_options());
  EnvOptions eo;
  eo.width = 32;
  eo.height = 32;
  eo.seed = 5;
  VectorEnv venv = VectorEnv::make(client, 5, eo, /*autoreset=*/true);
  ASSERT_EQ(venv.size(), 5u);
  std::set<uint64_t> ids;
  for (size_t i = 0; i < venv.size(); ++i) ids.insert(venv.env(i).id());
  EXPECT_EQ(ids.size(), 5u);
  const auto& first = venv.reset(77);
  ASSERT_EQ(first.size(), 5u);
  for (const StepResult& r : first) EXPECT_EQ(r.observation.step, 0);
  int ended = 0;
  for (int t = 0; t < 40; ++t) {
    const auto& rs = venv.step(std::vector<int>(5, 2));
    for (const StepResult& r : rs) {
      ASSERT_EQ(r.observation.rgb.size(), 32u * 32u * 3u);
      if (r.done()) {
        ++ended;
        EXPECT_EQ(r.observation.step, 0);
      }
    }
  }
  EXPECT_GE(ended, 5) << "30-step episodes in 40 steps: every env ended at least once";
  EXPECT_THROW(venv.step(std::vector<int>(4, 0)), Error);
}

TEST(ClientSdk, WithoutAutoresetAFinishedEpisodeMustBeReset) {
  Client client(embedded_options());
  VectorEnv venv = VectorEnv::make(client, 2, EnvOptions{}, /*autoreset=*/false);
  venv.reset(3);
  bool threw = false;
  for (int t = 0; t < 40 && !threw; ++t) {
    try {
      venv.step({2, 2});
    } catch (const ServerError& e) {
      EXPECT_EQ(e.code(), ErrorCode::kEpisodeOver) << e.what();
      EXPECT_NE(std::string(e.what()).find("VectorEnv index"), std::string::npos) << e.what();
      threw = true;
    }
  }
  EXPECT_TRUE(threw);
  venv.reset();
  EXPECT_EQ(venv.step({0, 1})[0].observation.step, 1);
}

}  // namespace
}  // namespace langground
