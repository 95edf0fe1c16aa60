// Scenario editing on a running server: a real langground-server process on a private domain,
// edited through the SDK and through langground-ctl; envs created on the edited scenarios.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "langground/langground.h"
#include "server/render/assets.h"
#include "server/render/camera.h"
#include "server/render/wad.h"
#include "tests/integration/server_process.h"
#include "tests/integration/test_domain.h"

namespace langground {
namespace {

using nlohmann::json;
using testing::private_domain;
using testing::ServerProcess;
using namespace std::chrono_literals;

const char* const kServer = LANGGROUND_SERVER_PATH;
const char* const kCtl = LANGGROUND_CTL_PATH;
constexpr int kW = 160, kH = 90;  // wide enough to tell the five Easy slots apart

ClientOptions client_options(int domain, const std::string& token = "") {
  ClientOptions o;
  o.domain = domain;
  o.name = "scenario-test";
  o.connect_timeout = 15s;
  o.request_timeout = 15s;
  o.editor_token = token;
  return o;
}

EnvOptions env_on(const std::string& scenario, uint64_t server, uint64_t seed = 1) {
  EnvOptions e;
  e.scenario = scenario;
  e.server_id = server;
  e.seed = seed;
  e.width = kW;
  e.height = kH;
  return e;
}

// A fresh, empty directory for one test, removed with everything in it (also on failure).
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/langground-scenario-test-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    const std::string cmd = "rm -rf '" + path + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "could not remove %s\n", path.c_str());
  }
};

bool wad_has_sprite(const std::string& lump) {
  static const render::Wad wad = render::Wad::open(render::default_wad_path());
  return wad.find_sprite(lump) >= 0;
}

// The benchmark plus one new object class (a copy of the red column with its own name, sprite
// and radius) and, as the only train instruction, one that targets it: every episode has it.
json lamp_scenario(const std::string& name, const std::string& sprite) {
  json doc = json::parse(sim::scenario_to_json(sim::benchmark_scenario()));
  doc["name"] = name;
  doc["version"] = 1;
  doc["description"] = "benchmark plus a floor lamp";
  json lamp = doc["classes"][0];
  lamp["name"] = "FloorLamp";
  lamp["type"] = "lamp";
  lamp["color"] = "white";
  lamp["size_word"] = "";
  lamp["size"] = 1000;
  lamp["sprite"] = sprite;
  lamp["frames"] = json::array({{{"letter", "A"}, {"tics", -1}, {"bright", true}}});
  lamp["radius"] = 16.0;
  doc["classes"].push_back(lamp);
  doc["instructions"]["train"] = json::array({{{"text", "Go to the floor lamp"}, {"targets", {"FloorLamp"}}}});
  return doc;
}

// Runs langground-ctl with `args`; returns its exit status and its output (stdout + stderr).
struct CtlResult {
  int rc = -1;
  std::string out;
};
CtlResult ctl(int domain, const std::string& args) {
  const std::string cmd = std::string(kCtl) + " --domain " + std::to_string(domain) +
                          " --timeout-ms 15000 " + args + " 2>&1";
  CtlResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

template <typename Fn>
ServerError expect_server_error(Fn&& fn, ErrorCode code, const std::vector<std::string>& needles) {
  try {
    fn();
  } catch (const ServerError& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    for (const std::string& n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << "'" << n << "' not in: " << e.what();
    return e;
  }
  ADD_FAILURE() << "no error; expected " << to_string(code);
  return ServerError(ErrorCode::kNone, "", "");
}

int slot_of_class(const StepResult& r, const std::string& cls) {
  const auto& objs = r.info.truth.objects;
  for (size_t k = 0; k < objs.size(); ++k)
    if (objs[k].class_name == cls) return static_cast<int>(k);
  return -1;
}

// The image column where the camera of `r` sees map point (x, y).
double projected_column(const StepResult& r, double x, double y) {
  const auto& t = r.info.truth;
  const double yaw = t.agent_angle_deg * M_PI / 180.0;
  const double forward = (x - t.agent_x) * std::cos(yaw) + (y - t.agent_y) * std::sin(yaw);
  const double right = (x - t.agent_x) * std::sin(yaw) - (y - t.agent_y) * std::cos(yaw);
  const double fx = render::CameraModel::kRefFx * kW / render::CameraModel::kRefWidth;
  return kW / 2.0 + fx * right / forward;
}

TEST(ScenarioIntegration, NewClassThroughSdkIsInTruthAndFrameAndArtSwapsAtReset) {
  ASSERT_TRUE(wad_has_sprite("POL1A0") && wad_has_sprite("CEYEA0")) << "Freedoom lacks the test sprites";
  const int domain = private_domain();
  const TempDir tmp;
  const std::string& dir = tmp.path;
  {
    ServerProcess server(kServer, domain, {"--allow-edit", "--scenario-dir", dir, "--status-ms", "200"});
    Client client(client_options(domain));
    const ScenarioInfo made = client.apply_scenario(lamp_scenario("lamps", "POL1").dump(), server.id());
    EXPECT_EQ(made.name, "lamps");
    EXPECT_EQ(made.version, 1);

    Env env = client.make_env(env_on("lamps", server.id(), 5));
    EXPECT_EQ(env.spec().scenario, "lamps");
    const StepResult first = env.reset(7);
    EXPECT_EQ(first.observation.instruction, "Go to the floor lamp");
    const int slot = slot_of_class(first, "FloorLamp");
    ASSERT_GE(slot, 0) << "the new class is not in the ground truth";
    EXPECT_EQ(first.info.truth.correct_slot, slot);
    EXPECT_EQ(first.info.truth.correct_class, 18);  // appended after the benchmark's 18
    const std::vector<uint8_t> pol1_frame = first.observation.rgb;

    // New art for the class: a running env keeps drawing the old version until its reset, which
    // rebuilds its renderer with the new sprite. Same seed, same layout: only the lamp differs.
    const ScenarioInfo v2 = client.set_scenario("lamps", {{"classes[18].sprite", "CEYE"}}, server.id());
    EXPECT_EQ(v2.version, 2);
    const StepResult again = env.reset(7);
    ASSERT_EQ(slot_of_class(again, "FloorLamp"), slot);
    const std::vector<uint8_t>& ceye_frame = again.observation.rgb;
    ASSERT_EQ(ceye_frame.size(), pol1_frame.size());
    int lo = kW, hi = -1;
    size_t differing = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const size_t i = (static_cast<size_t>(y) * kW + x) * 3;
        if (ceye_frame[i] != pol1_frame[i] || ceye_frame[i + 1] != pol1_frame[i + 1] ||
            ceye_frame[i + 2] != pol1_frame[i + 2]) {
          ++differing;
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    ASSERT_GT(differing, 20u) << "the sprite change did not show in the frame";
    const auto& o = again.info.truth.objects[slot];
    const double col = projected_column(again, o.x, o.y);
    // The difference sits where the lamp projects (a 16-unit-radius sprite at 128+ units is a
    // few dozen columns wide at most).
    EXPECT_LE(lo, col + 2) << "lamp column " << col;
    EXPECT_GE(hi, col - 2) << "lamp column " << col;
    EXPECT_LT(hi - lo, kW / 3) << "the change is not confined to the lamp: columns " << lo << ".." << hi;

    // The other objects' slots were drawn the same.
    for (size_t k = 0; k < again.info.truth.objects.size(); ++k)
      EXPECT_EQ(again.info.truth.objects[k].class_name, first.info.truth.objects[k].class_name);
  }
  {
    // A restarted server with the same directory offers the scenario again, at its last version.
    ServerProcess server(kServer, domain, {"--scenario-dir", dir, "--status-ms", "200"});
    Client client(client_options(domain));
    bool found = false;
    for (const ScenarioInfo& s : client.list_scenarios(server.id()))
      if (s.name == "lamps") {
        found = true;
        EXPECT_EQ(s.version, 2);
        EXPECT_FALSE(s.read_only);
      }
    EXPECT_TRUE(found) << server.log();
    const json doc = json::parse(client.get_scenario("lamps", server.id()));
    EXPECT_EQ(doc["classes"][18]["sprite"], "CEYE");
    Env env = client.make_env(env_on("lamps", server.id()));
    EXPECT_GE(slot_of_class(env.reset(3), "FloorLamp"), 0);
  }
}

TEST(ScenarioIntegration, RunningEpisodeKeepsItsVersionResetAdoptsTheNewest) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--allow-edit", "--status-ms", "200"});
  Client client(client_options(domain));
  EXPECT_EQ(client.create_scenario("short", "benchmark", server.id()).version, 1);
  Env env = client.make_env(env_on("short", server.id()));
  EXPECT_EQ(env.spec().max_steps, 30);
  EXPECT_EQ(env.spec().scenario_version, 1u);
  StepResult r = env.reset(11);
  EXPECT_EQ(r.info.scenario_version, 1u);
  EXPECT_EQ(r.info.max_steps, 30);
  for (int i = 0; i < 5; ++i) ASSERT_FALSE(env.step(0).done());  // turning never reaches anything
  EXPECT_EQ(client.set_scenario("short", {{"episode.max_steps", "8"}}, server.id()).version, 2);
  // Steps to the episode's end, turning; every step reports the version and limit it runs on.
  auto steps_to_end = [&](int taken, uint32_t version, int limit) {
    do {
      r = env.step(0);
      ++taken;
      EXPECT_EQ(r.info.scenario_version, version) << "step " << taken;
      EXPECT_EQ(r.info.max_steps, limit) << "step " << taken;
    } while (!r.done() && taken < 40);
    EXPECT_TRUE(r.truncated);
    return taken;
  };
  // This episode keeps the limit it started with: 30 steps, not 8.
  EXPECT_EQ(steps_to_end(5, 1, 30), 30);
  // The next episode runs on version 2.
  r = env.reset(12);
  EXPECT_EQ(r.info.scenario_version, 2u);
  EXPECT_EQ(steps_to_end(0, 2, 8), 8);
  // A deleted scenario: the env keeps the version it has; new envs cannot be made on it.
  client.delete_scenario("short", server.id());
  r = env.reset(13);
  EXPECT_EQ(r.info.scenario_version, 2u);
  EXPECT_EQ(steps_to_end(0, 2, 8), 8);
  expect_server_error([&] { client.make_env(env_on("short", server.id())); },
                      ErrorCode::kInvalidArgument, {"unknown scenario 'short'", "'benchmark'"});
  // An env on the benchmark never changes.
  Env bench = client.make_env(env_on("benchmark", server.id()));
  EXPECT_EQ(bench.spec().max_steps, 30);
  EXPECT_EQ(bench.spec().scenario_version, 1u);
}

// A version that validates but that dart throwing cannot lay out: six points at spacing 90 fit
// a 304 x 72 strip only in a zigzag, which random placement all but never finds (no success in
// 100,000 placement runs; a reset makes 1,000). A running env stays on the version it draws, its
// resets and steps served, and the server says why in its log; a new env on it gets the error.
TEST(ScenarioIntegration, AVersionThatCannotBeLaidOutLeavesRunningEnvsOnTheirOwn) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--allow-edit", "--status-ms", "200"});
  Client client(client_options(domain));
  EXPECT_EQ(client.create_scenario("tight", "benchmark", server.id()).version, 1);
  EnvOptions hard = env_on("tight", server.id());
  hard.difficulty = "hard";
  Env env = client.make_env(hard);
  EXPECT_EQ(env.reset(3).info.scenario_version, 1u);
  EXPECT_EQ(client.set_scenario("tight", {{"layouts.hard.poisson.x_range", "[32, 336]"},
                                          {"layouts.hard.poisson.y_range", "[352, 424]"}},
                                server.id()).version, 2);
  // The first reset after the edit tries version 2 and keeps version 1; the next does not try
  // again (an env tries the newest version only after a scenario edit), and both lay out in
  // version 1's region (y 352..672).
  for (uint64_t seed : {4, 5}) {
    const StepResult r = env.reset(seed);
    EXPECT_EQ(r.info.scenario_version, 1u) << "seed " << seed;
    int beyond_strip = 0;
    for (const ObjectTruth& o : r.info.truth.objects) beyond_strip += o.y > 424;
    EXPECT_GT(beyond_strip, 0) << "seed " << seed << ": laid out in the strip after all";
    EXPECT_EQ(env.step(0).info.scenario_version, 1u);
  }
  const std::string line = "keeps scenario 'tight' version 1: cannot lay out version 2";
  const auto deadline = std::chrono::steady_clock::now() + 10s;  // the log is read as it arrives
  while (server.log().find(line) == std::string::npos && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(50ms);
  const std::string log = server.log();
  const size_t first = log.find(line);
  EXPECT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find(line, first + 1), std::string::npos) << "tried more than once: " << log;
  expect_server_error([&] { client.make_env(hard); }, ErrorCode::kScenarioInvalid,
                      {"scenario 'tight' version 2 cannot lay out an episode", "cannot place 6 points"});
  // A version that can be laid out again is the env's at its next reset.
  EXPECT_EQ(client.set_scenario("tight", {{"layouts.hard.poisson.y_range", "[352, 672]"}}, server.id()).version, 3);
  EXPECT_EQ(env.reset(6).info.scenario_version, 3u);
  EXPECT_EQ(client.make_env(hard).spec().scenario_version, 3u);
}

// With autoreset the step that ends an episode already carries the next one's first observation:
// its version and step limit must be the new episode's (as its truth is), the flags the finished
// one's.
TEST(ScenarioIntegration, AutoresetStepCarriesTheNewEpisodesVersionAndLimit) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--allow-edit", "--status-ms", "200"});
  Client client(client_options(domain));
  EXPECT_EQ(client.create_scenario("short", "benchmark", server.id()).version, 1);
  VectorEnv venv(client, {env_on("short", server.id(), 1), env_on("short", server.id(), 2)});
  std::vector<uint64_t> first_episode;
  for (const StepResult& r : venv.reset(21)) {
    EXPECT_EQ(r.info.scenario_version, 1u);
    EXPECT_EQ(r.info.max_steps, 30);
    first_episode.push_back(r.info.episode);
  }
  const std::vector<int> turn(venv.size(), 0);  // turning never reaches anything
  for (int t = 1; t <= 5; ++t)
    for (const StepResult& r : venv.step(turn)) ASSERT_FALSE(r.done()) << "step " << t;
  EXPECT_EQ(client.set_scenario("short", {{"episode.max_steps", "8"}}, server.id()).version, 2);
  // Steps 6..29 stay on version 1; step 30 ends the episode and starts one on version 2; that one
  // ends 8 steps later (step 38) and the next starts on version 2 again.
  for (int t = 6; t <= 38; ++t) {
    const std::vector<StepResult>& rs = venv.step(turn);
    for (size_t i = 0; i < rs.size(); ++i) {
      SCOPED_TRACE("env " + std::to_string(i) + ", step " + std::to_string(t));
      const StepResult& r = rs[i];
      const bool ends = t == 30 || t == 38;
      ASSERT_EQ(r.done(), ends);
      EXPECT_EQ(r.truncated, ends);
      EXPECT_FALSE(r.terminated);
      const int later_episodes = t >= 38 ? 2 : t >= 30 ? 1 : 0;
      EXPECT_EQ(r.info.episode, first_episode[i] + later_episodes);
      EXPECT_EQ(r.info.scenario_version, later_episodes > 0 ? 2u : 1u);
      EXPECT_EQ(r.info.max_steps, later_episodes > 0 ? 8 : 30);
      EXPECT_EQ(r.observation.step, later_episodes == 0 ? t : later_episodes == 1 ? t - 30 : t - 38);
    }
  }
}

TEST(ScenarioIntegration, EveryValidationRuleNamesTheFieldWhileOthersAreServed) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--allow-edit", "--status-ms", "200"});
  Client editor(client_options(domain));
  editor.create_scenario("base", "benchmark", server.id());
  const std::string before = editor.get_scenario("base", server.id());

  // Another client steps an env throughout; none of its steps may fail.
  std::atomic<bool> stop{false};
  std::atomic<int> served{0}, failed{0};
  std::thread other([&] {
    try {
      Client c(client_options(domain));
      Env env = c.make_env(env_on("benchmark", server.id()));
      env.reset(1);
      while (!stop) {
        if (env.step(0).done()) env.reset();
        ++served;
      }
    } catch (const std::exception& e) {
      ++failed;
      ADD_FAILURE() << "the other client failed: " << e.what();
    }
  });

  const auto wait_until = std::chrono::steady_clock::now() + 20s;
  while (served == 0 && failed == 0 && std::chrono::steady_clock::now() < wait_until)
    std::this_thread::sleep_for(10ms);
  const int served_before = served;
  if (served_before == 0) {
    stop = true;
    other.join();
    FAIL() << "the other client never got going";
  }

  auto invalid_set = [&](const std::vector<FieldEdit>& edits, const std::vector<std::string>& needles) {
    expect_server_error([&] { editor.set_scenario("base", edits, server.id()); },
                        ErrorCode::kScenarioInvalid, needles);
  };
  invalid_set({{"classes[2].sprite", "ZZZZ"}}, {"classes[2]", "sprite = 'ZZZZ'", "ZZZZA0"});
  invalid_set({{"room.wall_texture", "NOTEXTUR"}}, {"room.wall_texture = 'NOTEXTUR'"});
  invalid_set({{"room.floor_flat", "NOFLAT"}}, {"room.floor_flat = 'NOFLAT'"});
  invalid_set({{"room.ceiling_flat", "NOCEIL"}}, {"room.ceiling_flat = 'NOCEIL'"});
  invalid_set({{"instructions.train[0].targets", "[]"}},
              {"instructions.train[0].targets", "no valid target"});
  invalid_set({{"layouts.easy.slot_y", "[384, 390, 512, 576, 640]"}},
              {"layouts.easy.slot_y[1] = 390", "overlaps slot 0"});
  invalid_set({{"episode.max_steps", "1000000000"}}, {"episode.max_steps = 1000000000"});
  invalid_set({{"room.light_level", "999"}}, {"room.light_level = 999"});
  invalid_set({{"rewards.wrong", "1e300"}}, {"rewards.wrong"});
  invalid_set({{"classes[0].radius", "-3"}}, {"classes[0].radius = -3"});
  invalid_set({{"episode.max_steps", "\"many\""}}, {"episode.max_steps", "expected a number"});
  invalid_set({{"no.such.field", "1"}}, {"no.such.field", "no field 'no'"});
  // Several problems at once: every one is named.
  invalid_set({{"episode.max_steps", "0"}, {"room.wall_texture", "NOTEXTUR"}, {"classes[1].sprite", "QQQQ"}},
              {"episode.max_steps = 0", "room.wall_texture = 'NOTEXTUR'", "sprite = 'QQQQ'"});

  // Whole documents: a target class that does not exist, an unknown sprite, not JSON at all.
  json doc = json::parse(before);
  doc["instructions"]["train"][0]["targets"] = json::array({"NoSuchClass"});
  expect_server_error([&] { editor.apply_scenario(doc.dump(), server.id()); },
                      ErrorCode::kScenarioInvalid, {"instructions.train[0].targets", "NoSuchClass"});
  json lamp = lamp_scenario("lamps", "XQXQ");
  expect_server_error([&] { editor.apply_scenario(lamp.dump(), server.id()); },
                      ErrorCode::kScenarioInvalid, {"classes[18] ('FloorLamp').sprite = 'XQXQ'"});
  expect_server_error([&] { editor.apply_scenario("{not json", server.id()); },
                      ErrorCode::kScenarioInvalid, {"not valid JSON"});
  json bad_name = json::parse(before);
  bad_name["name"] = "../escape";
  expect_server_error([&] { editor.apply_scenario(bad_name.dump(), server.id()); },
                      ErrorCode::kScenarioInvalid, {"'../escape'"});

  // Nothing changed, and nothing half-created.
  EXPECT_EQ(editor.get_scenario("base", server.id()), before);
  for (const ScenarioInfo& s : editor.list_scenarios(server.id())) {
    EXPECT_NE(s.name, "lamps");
    if (s.name == "base") {
      EXPECT_EQ(s.version, 1);
    }
  }
  // Read-only benchmark, unknown and taken names.
  expect_server_error([&] { editor.set_scenario("benchmark", {{"episode.max_steps", "5"}}, server.id()); },
                      ErrorCode::kScenarioReadOnly, {"'benchmark'", "read-only"});
  expect_server_error([&] { editor.delete_scenario("benchmark", server.id()); },
                      ErrorCode::kScenarioReadOnly, {"'benchmark'"});
  json as_bench = json::parse(before);
  as_bench["name"] = "benchmark";
  expect_server_error([&] { editor.apply_scenario(as_bench.dump(), server.id()); },
                      ErrorCode::kScenarioReadOnly, {"'benchmark'"});
  expect_server_error([&] { editor.get_scenario("ghost", server.id()); }, ErrorCode::kScenarioNotFound, {"'ghost'"});
  expect_server_error([&] { editor.create_scenario("x", "ghost", server.id()); },
                      ErrorCode::kScenarioNotFound, {"'ghost'"});
  expect_server_error([&] { editor.create_scenario("base", "benchmark", server.id()); },
                      ErrorCode::kScenarioExists, {"'base'"});

  const int served_during = served - served_before;
  RecordProperty("other_client_steps_during_rejections", served_during);
  stop = true;
  other.join();
  EXPECT_EQ(failed, 0);
  EXPECT_GT(served_during, 20) << "the other client was not served while scenarios were rejected";
  EXPECT_EQ(server.log().find("internal error"), std::string::npos) << server.log();
}

TEST(ScenarioIntegration, EditsNeedPermission) {
  const int domain = private_domain();
  {
    ServerProcess server(kServer, domain, {"--status-ms", "200"});
    Client client(client_options(domain));
    EXPECT_FALSE(client.list_scenarios(server.id()).empty());  // reading is always allowed
    expect_server_error([&] { client.create_scenario("mine", "benchmark", server.id()); },
                        ErrorCode::kPermissionDenied, {"read-only", "--allow-edit", "--editor-token"});
    const CtlResult r = ctl(domain, "--server-id " + std::to_string(server.id()) + " scenario create mine");
    EXPECT_EQ(r.rc, 1) << r.out;
    EXPECT_NE(r.out.find("--allow-edit"), std::string::npos) << r.out;
  }
  {
    ServerProcess server(kServer, domain, {"--editor-token", "s3cret", "--status-ms", "200"});
    Client anonymous(client_options(domain));
    expect_server_error([&] { anonymous.create_scenario("mine", "benchmark", server.id()); },
                        ErrorCode::kPermissionDenied, {"editor token", "none was given"});
    Client wrong(client_options(domain, "guess"));
    expect_server_error([&] { wrong.create_scenario("mine", "benchmark", server.id()); },
                        ErrorCode::kPermissionDenied, {"wrong"});
    Client editor(client_options(domain, "s3cret"));
    EXPECT_EQ(editor.create_scenario("mine", "benchmark", server.id()).version, 1);
    const std::string id = "--server-id " + std::to_string(server.id());
    EXPECT_EQ(ctl(domain, id + " scenario set mine episode.max_steps=9").rc, 1);
    const CtlResult ok = ctl(domain, id + " --token s3cret scenario set mine episode.max_steps=9");
    EXPECT_EQ(ok.rc, 0) << ok.out;
    EXPECT_NE(ok.out.find("version 2"), std::string::npos) << ok.out;
  }
}

TEST(ScenarioIntegration, CommandLineTool) {
  ASSERT_TRUE(wad_has_sprite("FCANA0"));
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--allow-edit", "--status-ms", "200", "--name", "ctl-test"});
  const TempDir tmp;
  const std::string file = tmp.path + "/cans.json";
  std::ofstream(file) << lamp_scenario("cans", "FCAN").dump(1);

  CtlResult r = ctl(domain, "scenario create copy1 --from benchmark");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("created scenario 'copy1' (version 1)"), std::string::npos) << r.out;
  r = ctl(domain, "scenario apply " + file);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("'cans' is now at version 1"), std::string::npos) << r.out;
  r = ctl(domain, "scenario set copy1 episode.max_steps=12 rewards.wrong=-0.5 'classes[3].radius=18'");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("version 2"), std::string::npos) << r.out;
  r = ctl(domain, "scenario show copy1");
  ASSERT_EQ(r.rc, 0) << r.out;
  const json shown = json::parse(r.out);
  EXPECT_EQ(shown["episode"]["max_steps"], 12);
  EXPECT_EQ(shown["rewards"]["wrong"], -0.5);
  EXPECT_EQ(shown["classes"][3]["radius"], 18.0);
  r = ctl(domain, "scenario list");
  EXPECT_EQ(r.rc, 0) << r.out;
  for (const char* line : {"benchmark", "read-only", "copy1", "v2", "cans", "19 classes, 1 train"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << " not in: " << r.out;

  // The CLI-made scenario hosts envs with the new object.
  {
    Client client(client_options(domain));
    Env env = client.make_env(env_on("cans", server.id()));
    const StepResult first = env.reset(2);
    const int slot = slot_of_class(first, "FloorLamp");
    ASSERT_GE(slot, 0);
    EXPECT_EQ(first.info.truth.correct_slot, slot);
    r = ctl(domain, "status");
    EXPECT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("ctl-test"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("envs 1/1024"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("steps/s"), std::string::npos) << r.out;
  }

  // Server errors: exit 1 with the server's explanation.
  r = ctl(domain, "scenario set copy1 room.wall_texture=NOTEXTUR");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("room.wall_texture = 'NOTEXTUR'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nothing was changed"), std::string::npos) << r.out;
  r = ctl(domain, "scenario delete benchmark");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("read-only"), std::string::npos) << r.out;
  r = ctl(domain, "scenario show ghost");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("'ghost'"), std::string::npos) << r.out;
  // Usage errors: exit 2, before any request.
  for (const char* bad : {"", "scenario", "scenario frobnicate", "scenario show", "scenario set copy1",
                          "scenario set copy1 nokeyvalue", "scenario create a --from", "status extra",
                          "--domain 999 status", "--server-id abc scenario list", "--bogus status"}) {
    r = ctl(domain, bad);
    EXPECT_EQ(r.rc, 2) << "'" << bad << "': " << r.out;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << r.out;
  }
  r = ctl(domain, "scenario apply /nonexistent/file.json");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/file.json"), std::string::npos) << r.out;

  r = ctl(domain, "scenario delete copy1");
  EXPECT_EQ(r.rc, 0) << r.out;
  r = ctl(domain, "scenario list");
  EXPECT_EQ(r.out.find("copy1"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace langground
