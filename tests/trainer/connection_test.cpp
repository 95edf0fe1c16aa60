// The trainer's connection flags: --scenario-dir reaches the embedded server, and is refused where
// it cannot apply, naming the flag and its value.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/sim/scenario.h"
#include "tests/trainer/test_dirs.h"
#include "trainer/cli_args.h"
#include "trainer/connection.h"

namespace langground::trainer {
namespace {

ConnectionOptions parsed(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  ArgParser p("demo", "A command that connects.");
  add_connection_flags(p);
  p.parse(static_cast<int>(argv.size()), argv.data());
  return connection_options(p);
}

std::string usage_error(std::vector<std::string> args) {
  try {
    parsed(std::move(args));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(Connection, TheEmbeddedServerOffersTheScenariosOfScenarioDir) {
  testing::TempDir tmp;
  sim::Scenario few = sim::benchmark_scenario();
  few.name = "few-words";
  few.train.resize(3);
  std::ofstream(tmp.path + "/few-words.json") << sim::scenario_to_json(few);
  const ConnectionOptions o = parsed({"--scenario-dir", tmp.path});
  EXPECT_EQ(o.scenario_dir, tmp.path);
  std::unique_ptr<Client> client = connect(o);
  std::set<std::string> names;
  for (const ScenarioInfo& info : client->list_scenarios()) names.insert(info.name);
  EXPECT_EQ(names, (std::set<std::string>{"benchmark", "few-words"}));
  EnvOptions eo;
  eo.scenario = "few-words";
  Env env = client->make_env(eo);
  std::set<std::string> said;
  for (int i = 0; i < 20; ++i) said.insert(env.reset().observation.instruction);
  EXPECT_LE(said.size(), 3u) << "its episodes pose its own three train instructions";
  EXPECT_EQ(train_instructions(tmp.path + "/few-words.json").size(), 3u);
}

TEST(Connection, ScenarioDirIsRefusedForARemoteServerOrAMissingDirectory) {
  testing::TempDir tmp;
  const std::string remote = usage_error({"--server", "remote", "--scenario-dir", tmp.path});
  EXPECT_NE(remote.find("--scenario-dir " + tmp.path), std::string::npos) << remote;
  EXPECT_NE(remote.find("--server embedded"), std::string::npos) << remote;
  const std::string missing = usage_error({"--scenario-dir", tmp.path + "/absent"});
  EXPECT_NE(missing.find(tmp.path + "/absent: no such directory"), std::string::npos) << missing;
  EXPECT_FALSE(std::filesystem::exists(tmp.path + "/absent")) << "nothing is created";
}

}  // namespace
}  // namespace langground::trainer
