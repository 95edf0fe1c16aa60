// End-to-end tests: a real langground-server process on a private domain, driven through the SDK.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "client_sdk/src/client_core.h"
#include "langground/langground.h"
#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/scenario.h"
#include "tests/integration/server_process.h"
#include "tests/integration/test_domain.h"

namespace langground {
namespace {

using testing::private_domain;
using testing::ServerProcess;
using namespace std::chrono_literals;

const char* const kServer = LANGGROUND_SERVER_PATH;

ClientOptions client_options(int domain, const std::string& name = "test") {
  ClientOptions o;
  o.domain = domain;
  o.name = name;
  o.connect_timeout = 15s;
  o.request_timeout = 15s;
  return o;
}

EnvOptions env_options(uint64_t server, uint64_t seed, int w = 64, int h = 64,
                       const std::string& difficulty = "easy") {
  EnvOptions e;
  e.server_id = server;
  e.seed = seed;
  e.width = w;
  e.height = h;
  e.difficulty = difficulty;
  return e;
}

// The same episode stepped over DDS and in this process must give identical bytes and rewards.
void expect_same_as_local(uint64_t server, Client& client, uint64_t seed, int w, int h,
                          const std::string& difficulty) {
  Env env = client.make_env(env_options(server, seed, w, h, difficulty));
  auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  auto assets = render::Assets::load(render::default_wad_path(), *scenario);
  sim::EnvConfig cfg;
  cfg.difficulty = sim::parse_difficulty(difficulty);
  cfg.seed = seed;
  sim::Env local(scenario, cfg);
  auto renderer = render::make_renderer(render::Backend::kSoftware, assets, scenario, w, h);
  std::vector<uint8_t> frame(static_cast<size_t>(w) * h * 3);
  std::mt19937 actions(static_cast<uint32_t>(seed));
  for (int episode = 0; episode < 3; ++episode) {
    const StepResult& first = env.reset();
    local.reset();
    renderer->render(local.state(), frame.data());
    ASSERT_EQ(first.observation.rgb, frame) << "reset frame, episode " << episode;
    ASSERT_EQ(first.observation.instruction, local.instruction().text);
    ASSERT_EQ(first.info.truth.correct_slot, local.state().correct_slot);
    int steps = 0;
    for (;;) {
      const int a = static_cast<int>(actions() % 3);
      const StepResult& r = env.step(a);
      const sim::StepOutcome o = local.step(a);
      renderer->render(local.state(), frame.data());
      ++steps;
      ASSERT_EQ(r.observation.rgb, frame) << "episode " << episode << " step " << steps;
      ASSERT_EQ(r.reward, o.reward);
      ASSERT_EQ(r.terminated, o.terminated);
      ASSERT_EQ(r.truncated, o.truncated);
      ASSERT_EQ(r.info.success, o.success);
      ASSERT_EQ(r.info.reached_slot, o.reached_slot);
      ASSERT_EQ(r.observation.step, local.state().step);
      ASSERT_DOUBLE_EQ(r.info.truth.agent_x, local.state().agent.x);
      ASSERT_DOUBLE_EQ(r.info.truth.agent_y, local.state().agent.y);
      ASSERT_EQ(r.info.truth.objects.size(), local.state().objects.size());
      if (r.done()) break;
      ASSERT_LE(steps, 30);
    }
  }
}

TEST(ServerIntegration, FramesAndRewardsMatchTheInProcessSimulator) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  Client client(client_options(domain));
  expect_same_as_local(server.id(), client, 11, 64, 64, "easy");
  expect_same_as_local(server.id(), client, 12, 300, 168, "medium");
}

TEST(ServerIntegration, LargeFramesArrive) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  Client client(client_options(domain));
  Env env = client.make_env(env_options(server.id(), 3, 640, 480));
  for (int i = 0; i < 3; ++i) {
    const StepResult& r = env.reset();
    ASSERT_EQ(r.observation.rgb.size(), 640u * 480u * 3u);
    ASSERT_EQ(r.observation.width, 640);
    env.step(2);
  }
}

TEST(ServerIntegration, ClientOfAnotherProtocolVersionIsToldBothVersions) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  ClientOptions o = client_options(domain);
  o.protocol_version = kProtocolVersion + 1;
  Client client(o);
  try {
    client.handshake(server.id());
    FAIL() << "handshake with a mismatched version succeeded";
  } catch (const VersionMismatchError& e) {
    const std::string m = e.server_message();
    EXPECT_NE(m.find("protocol version " + std::to_string(kProtocolVersion + 1)), std::string::npos) << m;
    EXPECT_NE(m.find("protocol version " + std::to_string(kProtocolVersion)), std::string::npos) << m;
    EXPECT_EQ(e.code(), ErrorCode::kVersionMismatch);
  }
}

// Sends one raw step request through the SDK's core and returns the error it gets.
ErrorCode raw_step(Client& client, uint64_t server, uint64_t env_id, int action, std::string* message) {
  wire::Request req;
  req.kind(wire::REQUEST_STEP);
  req.envs().resize(1);
  req.envs()[0].env_id(env_id);
  req.envs()[0].action(action);
  StepResult result;
  detail::Call call;
  call.results = &result;
  client.core()->send(req, call, server);
  try {
    client.core()->wait(call, "a raw step", 10s);
  } catch (const ServerError& e) {
    *message = e.server_message();
    return e.code();
  }
  return ErrorCode::kNone;
}

TEST(ServerIntegration, BadInputGetsAnErrorAndOthersKeepBeingServed) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  Client owner(client_options(domain, "owner"));
  Client other(client_options(domain, "other"));
  Env env = owner.make_env(env_options(server.id(), 5));

  // A bystander keeps stepping while the bad requests arrive.
  std::atomic<bool> stop{false};
  std::atomic<int> bystander_steps{0};
  std::string bystander_error;
  std::thread bystander([&] {
    try {
      Client c(client_options(domain, "bystander"));
      Env e = c.make_env(env_options(server.id(), 6));
      e.reset();
      while (!stop) {
        if (e.step(1).done()) e.reset();
        ++bystander_steps;
      }
    } catch (const std::exception& ex) {
      bystander_error = ex.what();
    }
  });

  auto wait_steps = [&](int at_least) {
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (bystander_steps < at_least && bystander_error.empty() &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(10ms);
  };
  wait_steps(1);
  const int steps_before = bystander_steps;

  auto expect_error = [](auto&& fn, ErrorCode code, const std::string& needle) {
    try {
      fn();
      ADD_FAILURE() << "no error; expected " << to_string(code);
    } catch (const ServerError& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error([&] { env.step(0); }, ErrorCode::kNotReset, "before the first reset");
  env.reset();
  expect_error([&] { env.step(7); }, ErrorCode::kInvalidAction, "action 7");
  expect_error([&] { env.step(-1); }, ErrorCode::kInvalidAction, "action -1");
  expect_error([&] { owner.make_env(env_options(server.id(), 1, 100000, 100000)); },
               ErrorCode::kInvalidArgument, "100000x100000");
  expect_error([&] { owner.make_env(env_options(server.id(), 1, 64, 64, "nightmare")); },
               ErrorCode::kInvalidArgument, "nightmare");
  EnvOptions bad_backend = env_options(server.id(), 1);
  bad_backend.render_backend = "vulkan";
  expect_error([&] { owner.make_env(bad_backend); }, ErrorCode::kInvalidArgument, "vulkan");
  EnvOptions bad_scenario = env_options(server.id(), 1);
  bad_scenario.scenario = "castle";
  expect_error([&] { owner.make_env(bad_scenario); }, ErrorCode::kInvalidArgument, "castle");

  other.handshake(server.id());
  std::string msg;
  EXPECT_EQ(raw_step(other, server.id(), env.id(), 0, &msg), ErrorCode::kNotOwner) << msg;
  EXPECT_EQ(raw_step(other, server.id(), env.id() + (1ull << 32), 0, &msg), ErrorCode::kUnknownEnv) << msg;
  EXPECT_NE(msg.find(std::to_string(env.id() + (1ull << 32))), std::string::npos) << msg;
  EXPECT_EQ(raw_step(other, server.id(), 999999999, 0, &msg), ErrorCode::kUnknownEnv) << msg;

  // Unknown request kind.
  {
    wire::Request req;
    req.kind(static_cast<wire::RequestKind>(77));
    wire::Reply reply;
    detail::Call call;
    call.control = &reply;
    other.core()->send(req, call, server.id());
    try {
      other.core()->wait(call, "an unknown request", 10s);
      ADD_FAILURE() << "unknown request kind accepted";
    } catch (const ServerError& e) {
      EXPECT_EQ(e.code(), ErrorCode::kUnknownRequest);
      EXPECT_NE(std::string(e.what()).find("77"), std::string::npos) << e.what();
    }
  }

  // Step after the episode ended.
  env.reset();
  while (!env.step(2).done()) {
  }
  expect_error([&] { env.step(2); }, ErrorCode::kEpisodeOver, "after the episode ended");
  // The env itself still works after all that.
  EXPECT_EQ(env.reset().observation.step, 0);
  EXPECT_EQ(env.step(0).observation.step, 1);

  wait_steps(steps_before + 10);
  stop = true;
  bystander.join();
  EXPECT_EQ(bystander_error, "");
  EXPECT_GE(steps_before, 1);
  EXPECT_GE(bystander_steps.load(), steps_before + 10) << "the bystander kept being served";
  EXPECT_EQ(kill(server.pid(), 0), 0) << "server died";
}

TEST(ServerIntegration, EightClientsAtOnce) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  constexpr int kClients = 8;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(kClients);
  std::vector<int> episodes(kClients, 0);
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      try {
        Client c(client_options(domain, "client-" + std::to_string(i)));
        Env e = c.make_env(env_options(server.id(), 100 + i));
        for (int ep = 0; ep < 2; ++ep) {
          e.reset();
          int steps = 0;
          while (!e.step((steps++ + i) % 3).done()) {
          }
          ++episodes[i];
        }
      } catch (const std::exception& ex) {
        errors[i] = ex.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kClients; ++i) {
    EXPECT_EQ(errors[i], "") << "client " << i;
    EXPECT_EQ(episodes[i], 2) << "client " << i;
  }
}

// Reads a child's output until `marker` has appeared (empty: until the pipe closes).
std::string read_output(int fd, const std::string& marker = "") {
  std::string output;
  char buf[256];
  while (marker.empty() || output.find(marker) == std::string::npos) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    output.append(buf, static_cast<size_t>(n));
  }
  return output;
}

// Kills and reaps a child process still running when a test ends early (a failed ASSERT), so no
// stopped child is left behind.
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// Waits until the server's status reports `envs` open envs; returns the last count seen.
int wait_for_envs_open(Client& client, uint64_t server, int envs, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int seen = -1;
  while (std::chrono::steady_clock::now() < deadline) {
    for (const ServerInfo& s : client.servers())
      if (s.id == server) seen = static_cast<int>(s.envs_open);
    if (seen == envs) return seen;
    std::this_thread::sleep_for(50ms);
  }
  return seen;
}

// Shared-memory files a process owns: Fast DDS keeps "<name>_el" open for each of them.
std::vector<std::string> owned_shm_files(pid_t pid) {
  std::vector<std::string> owned;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  for (int fd = 0; fd < 4096; ++fd) {
    char target[512];
    const ssize_t n = readlink((dir + "/" + std::to_string(fd)).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    const std::string t(target, static_cast<size_t>(n));
    if (t.rfind("/dev/shm/fastrtps_", 0) == 0 && t.size() > 3 && t.compare(t.size() - 3, 3, "_el") == 0)
      owned.push_back(t.substr(0, t.size() - 3));
  }
  return owned;
}

// Starts argv[0] with its stdout on a pipe whose read end lands in *read_fd; -1 if it could not.
pid_t spawn_piped(const std::vector<std::string>& argv, int* read_fd) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  if (child < 0) close(fds[0]);
  else *read_fd = fds[0];
  return child;
}

TEST(ServerIntegration, KilledClientHasItsEnvsReclaimed) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "100", "--lease-ms", "1500"});
  int out = -1;
  const pid_t child = spawn_piped(
      {LANGGROUND_CHILD_CLIENT_PATH, std::to_string(domain), std::to_string(server.id()), "3"}, &out);
  ASSERT_GE(child, 0);
  char buf[16] = {0};
  ASSERT_GT(read(out, buf, 5), 0);
  close(out);
  ASSERT_EQ(std::string(buf, 5), "READY");

  Client observer(client_options(domain, "observer"));
  ASSERT_EQ(wait_for_envs_open(observer, server.id(), 3, 10s), 3);
  const std::vector<std::string> child_shm = owned_shm_files(child);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  // A killed process cannot clean up; remove what it owned so the test leaves /dev/shm as it was.
  for (const std::string& f : child_shm) {
    unlink((f + "_el").c_str());
    unlink(f.c_str());
    const std::string name = f.substr(f.rfind('/') + 1);
    unlink(("/dev/shm/sem." + name + "_mutex").c_str());
  }
  EXPECT_EQ(wait_for_envs_open(observer, server.id(), 0, 10s), 0);
  EXPECT_NE(server.log().find("lease expired"), std::string::npos) << server.log();
  // The server keeps serving.
  Env env = observer.make_env(env_options(server.id(), 1));
  EXPECT_EQ(env.reset().observation.step, 0);
}

// A create whose reply comes after the caller stopped waiting still made an env on the server:
// the client closes it when the late reply arrives, rather than holding the slot while it lives.
TEST(ServerIntegration, AnEnvCreatedAfterItsRequestTimedOutIsClosed) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "100"});
  Client observer(client_options(domain, "observer"));
  ClientOptions impatient = client_options(domain, "impatient");
  impatient.request_timeout = 0ms;  // gives up at once: nearly every reply comes late
  Client client(impatient);
  // Even at 0 ms a reply can beat the first look for it (the caller descheduled between the send
  // and the wait, on a loaded machine): such an env is closed by its handle here, so keep creating
  // until five have timed out.
  int timed_out = 0, attempts = 0;
  for (; timed_out < 5 && attempts < 20; ++attempts) {
    try {
      Env env = client.make_env(env_options(server.id(), static_cast<uint64_t>(attempts), 320, 240));
    } catch (const TimeoutError&) {
      ++timed_out;
    }
  }
  ASSERT_EQ(timed_out, 5) << "in " << attempts << " creates";
  // Statuses published after the creates (every 100 ms): without the close they report 5 open.
  std::this_thread::sleep_for(400ms);
  EXPECT_EQ(wait_for_envs_open(observer, server.id(), 0, 10s), 0) << timed_out << " creates timed out";
}

// A VectorEnv frees its envs with one request per server: on a live server they are closed, and
// on one that has stopped answering, tearing down waits ~2 s in all, not 2 s per env.
TEST(ServerIntegration, VectorEnvClosesItsEnvsOneRequestPerServer) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "100"});
  Client client(client_options(domain));
  Client observer(client_options(domain, "observer"));
  VectorEnv live = VectorEnv::make(client, 8, env_options(server.id(), 1));
  ASSERT_EQ(wait_for_envs_open(observer, server.id(), 8, 10s), 8);
  live.close();
  EXPECT_FALSE(live.env(0).is_open());
  EXPECT_EQ(wait_for_envs_open(observer, server.id(), 0, 10s), 0);
  double seconds = 0;
  {
    auto silent = std::make_unique<VectorEnv>(VectorEnv::make(client, 8, env_options(server.id(), 2)));
    ASSERT_EQ(wait_for_envs_open(observer, server.id(), 8, 10s), 8);  // so the 0 below is news
    ASSERT_EQ(kill(server.pid(), SIGSTOP), 0);
    const auto start = std::chrono::steady_clock::now();
    silent.reset();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(kill(server.pid(), SIGCONT), 0);
  }
  EXPECT_LT(seconds, 6.0) << "8 envs closed one by one wait 16 s";
  EXPECT_EQ(wait_for_envs_open(observer, server.id(), 0, 10s), 0);
}

// A client stopped past its lease loses its envs; once continued, the same Client handshakes
// again on its next request instead of being refused for as long as it lives.
TEST(ServerIntegration, ClientWhoseLeaseExpiredConnectsAgain) {
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "100", "--lease-ms", "1500"});
  int out = -1;
  const pid_t child = spawn_piped(
      {LANGGROUND_CHILD_CLIENT_PATH, std::to_string(domain), std::to_string(server.id()), "1", "reconnect"}, &out);
  ASSERT_GE(child, 0);
  ChildGuard guard{child};
  std::string output = read_output(out, "READY");
  ASSERT_NE(output.find("READY"), std::string::npos) << output;
  // Continued only once the server has reclaimed the stopped client's env.
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (server.log().find("lease expired") == std::string::npos && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(50ms);
  ASSERT_NE(server.log().find("lease expired"), std::string::npos) << server.log();
  ASSERT_EQ(kill(child, SIGCONT), 0);
  output += read_output(out);
  close(out);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  guard.pid = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("RECONNECTED"), std::string::npos) << output;
  EXPECT_NE(output.find("OLD "), std::string::npos) << output;
  EXPECT_EQ(output.find("OLD stepped"), std::string::npos) << output;
}

TEST(ServerIntegration, StoppedAndContinuedServerKeepsItsClientsEnvs) {
  // A server stopped for longer than its lease (SIGSTOP; an embedded server stops with its
  // trainer) heard nobody meanwhile: resuming it must not reclaim its clients' envs.
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "100", "--lease-ms", "400"});
  Client client(client_options(domain, "patient"));
  Env env = client.make_env(env_options(server.id(), 3));
  env.reset();
  ASSERT_EQ(kill(server.pid(), SIGSTOP), 0);
  std::this_thread::sleep_for(1500ms);
  ASSERT_EQ(kill(server.pid(), SIGCONT), 0);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(env.step(1).observation.step, 1u);
  EXPECT_EQ(server.log().find("lease expired"), std::string::npos) << server.log();
  EXPECT_NE(server.log().find("pause; client leases extended"), std::string::npos) << server.log();
}

TEST(ServerIntegration, StoppedAndContinuedTrainerWithEmbeddedServerGoesOn) {
  // The whole process stopped mid-stepping for longer than both its lease (400 ms) and its
  // request timeout (500 ms): on SIGCONT neither side may count the pause as silence.
  int out = -1;
  const pid_t child = spawn_piped({LANGGROUND_EMBEDDED_STEPPER_PATH, std::to_string(private_domain()), "4"}, &out);
  ASSERT_GE(child, 0);
  std::string output = read_output(out, "READY");
  ASSERT_NE(output.find("READY"), std::string::npos) << output;
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(kill(child, SIGSTOP), 0);
  std::this_thread::sleep_for(1500ms);
  ASSERT_EQ(kill(child, SIGCONT), 0);
  output += read_output(out);
  close(out);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("STEPS"), std::string::npos) << output;
}

TEST(ServerIntegration, ShutdownLeavesNothingInDevShm) {
  const int domain = private_domain();
  auto server = std::make_unique<ServerProcess>(kServer, domain, std::vector<std::string>{"--status-ms", "200"});
  {
    Client client(client_options(domain));
    Env env = client.make_env(env_options(server->id(), 2));
    env.reset();
    env.step(2);
  }
  const std::vector<std::string> files = server->shm_files();
  EXPECT_FALSE(files.empty()) << "the server uses shared memory";
  EXPECT_EQ(server->stop(SIGTERM), 0);
  for (const std::string& f : files) EXPECT_NE(access(f.c_str(), F_OK), 0) << f << " left behind";
  EXPECT_NE(server->log().find("stopped"), std::string::npos);
}

TEST(ServerIntegration, VectorEnvOverTwoServersWithAutoreset) {
  const int domain = private_domain();
  ServerProcess a(kServer, domain, {"--status-ms", "200"});
  ServerProcess b(kServer, domain, {"--status-ms", "200"});
  Client client(client_options(domain));
  client.wait_for_servers(2, 15s);
  VectorEnv venv = VectorEnv::make(client, 6, env_options(0, 40));
  ASSERT_EQ(venv.size(), 6u);
  int on_a = 0, on_b = 0;
  for (size_t i = 0; i < venv.size(); ++i) {
    on_a += venv.env(i).server_id() == a.id();
    on_b += venv.env(i).server_id() == b.id();
  }
  EXPECT_EQ(on_a, 3);
  EXPECT_EQ(on_b, 3);
  // Successive VectorEnvs start on different servers: one env per worker does not put every
  // worker on the first server.
  VectorEnv one = VectorEnv::make(client, 1, env_options(0, 41));
  VectorEnv other = VectorEnv::make(client, 1, env_options(0, 42));
  EXPECT_NE(one.env(0).server_id(), other.env(0).server_id());
  venv.reset(1000);
  std::vector<int> actions(6, 2);
  int finished = 0;
  for (int t = 0; t < 70; ++t) {
    const auto& rs = venv.step(actions);
    for (const StepResult& r : rs) {
      if (r.done()) {
        ++finished;
        EXPECT_EQ(r.observation.step, 0) << "autoreset returns the new episode's first frame";
        EXPECT_GE(r.info.episode, 2u);
      }
    }
  }
  EXPECT_GE(finished, 6);
}

}  // namespace
}  // namespace langground

namespace langground {
namespace {

TEST(ServerIntegration, CycloneDdsClientCreatesAndStepsAnEnv) {
#ifndef LANGGROUND_CYCLONE_CLIENT_PATH
  GTEST_SKIP() << "built without Cyclone DDS";
#else
  const int domain = private_domain();
  ServerProcess server(kServer, domain, {"--status-ms", "200"});
  const std::string cmd = std::string(LANGGROUND_CYCLONE_CLIENT_PATH) + " " +
                          std::to_string(domain) + " " + std::to_string(server.id()) + " 2>&1";
  FILE* out = popen(cmd.c_str(), "r");
  ASSERT_NE(out, nullptr);
  std::string text;
  char buf[512];
  while (fgets(buf, sizeof buf, out)) text += buf;
  const int status = pclose(out);
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("OK env"), std::string::npos) << text;
#endif
}

}  // namespace
}  // namespace langground
