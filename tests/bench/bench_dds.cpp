// langground-bench-dds: what DDS costs. For each frame size: the simulator's own in-process
// steps/s (step + software render), single-env round trips to a server in another process (SHM)
// and to an in-process server, and VectorEnv throughput with 16 and 64 envs; every DDS number is
// shown beside the simulator's own rate as a ratio.
//
// usage: langground-bench-dds [--steps N] [--sizes 64x64,300x168] [--server PATH]
// (the server defaults to langground-server beside this executable)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "langground/langground.h"
#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/scenario.h"
#include "tests/integration/server_process.h"
#include "tests/integration/test_domain.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace langground;

struct Size {
  int w, h;
};

struct Row {
  std::string what;
  double p50_us = -1, p99_us = -1, steps_per_s = 0;
};

double raw_sim_rate(Size s, int steps) {
  auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  auto assets = render::Assets::load(render::default_wad_path(), *scenario);
  sim::EnvConfig cfg;
  cfg.seed = 1;
  sim::Env env(scenario, cfg);
  auto r = render::make_renderer(render::Backend::kSoftware, assets, scenario, s.w, s.h);
  std::vector<uint8_t> frame(static_cast<size_t>(s.w) * s.h * 3);
  std::mt19937 rng(1);
  env.reset();
  const auto t0 = Clock::now();
  for (int i = 0; i < steps; ++i) {
    env.step(static_cast<int>(rng() % 3));
    r->render(env.state(), frame.data());
    if (env.done()) env.reset();
  }
  return steps / std::chrono::duration<double>(Clock::now() - t0).count();
}

Row single_env(Client& client, uint64_t server, Size s, int steps, const std::string& what) {
  EnvOptions o;
  o.server_id = server;
  o.width = s.w;
  o.height = s.h;
  o.seed = 1;
  Env env = client.make_env(o);
  std::mt19937 rng(1);
  env.reset();
  for (int i = 0; i < 200; ++i)
    if (env.step(static_cast<int>(rng() % 3)).done()) env.reset();
  std::vector<double> rtt;
  rtt.reserve(steps);
  double busy = 0;
  for (int i = 0; i < steps; ++i) {
    const auto t0 = Clock::now();
    const bool done = env.step(static_cast<int>(rng() % 3)).done();
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    rtt.push_back(dt * 1e6);
    busy += dt;
    if (done) env.reset();
  }
  std::sort(rtt.begin(), rtt.end());
  Row row;
  row.what = what;
  row.p50_us = rtt[rtt.size() / 2];
  row.p99_us = rtt[rtt.size() * 99 / 100];
  row.steps_per_s = steps / busy;
  return row;
}

Row vector_env(Client& client, uint64_t server, Size s, int n, int steps, const std::string& what) {
  EnvOptions o;
  o.server_id = server;
  o.width = s.w;
  o.height = s.h;
  o.seed = 1;
  VectorEnv v = VectorEnv::make(client, n, o, true);
  v.reset(1);
  std::vector<int> actions(n);
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    for (int& a : actions) a = static_cast<int>(rng() % 3);
    v.step(actions);
  }
  const int batches = std::max(10, steps / n);
  const auto t0 = Clock::now();
  for (int i = 0; i < batches; ++i) {
    for (int& a : actions) a = static_cast<int>(rng() % 3);
    v.step(actions);
  }
  Row row;
  row.what = what;
  row.steps_per_s = static_cast<double>(batches) * n / std::chrono::duration<double>(Clock::now() - t0).count();
  return row;
}

void print(const Row& r, double raw) {
  auto num = [](double v) { return v < 0 ? std::string("-") : std::to_string(static_cast<long>(v + 0.5)); };
  std::printf("| %-38s | %8s | %8s | %10.0f | %6.2f |\n", r.what.c_str(), num(r.p50_us).c_str(),
              num(r.p99_us).c_str(), r.steps_per_s, r.steps_per_s / raw);
}

}  // namespace

std::string server_beside_me() {
  char self[4096] = {0};
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string("./x");
  return dir.substr(0, dir.rfind('/')) + "/langground-server";
}

int main(int argc, char** argv) {
  int steps = 3000;
  std::string server_path = server_beside_me();
  std::vector<Size> sizes = {{64, 64}, {300, 168}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--steps" && i + 1 < argc) {
      steps = std::max(100, std::atoi(argv[++i]));
    } else if (a == "--server" && i + 1 < argc) {
      server_path = argv[++i];
    } else if (a == "--sizes" && i + 1 < argc) {
      sizes.clear();
      std::string list = argv[++i];
      size_t at = 0;
      while (at < list.size()) {
        const size_t comma = std::min(list.find(',', at), list.size());
        const std::string item = list.substr(at, comma - at);
        const size_t x = item.find('x');
        if (x == std::string::npos) {
          std::fprintf(stderr, "--sizes: '%s' is not WxH\n", item.c_str());
          return 2;
        }
        sizes.push_back({std::stoi(item.substr(0, x)), std::stoi(item.substr(x + 1))});
        at = comma + 1;
      }
    } else {
      std::fprintf(stderr, "usage: %s [--steps N] [--sizes 64x64,300x168] [--server PATH]\n", argv[0]);
      return 2;
    }
  }
  try {
    const int domain = langground::testing::private_domain();
    langground::testing::ServerProcess remote(server_path, domain, {"--status-ms", "500", "--quiet"});
    ClientOptions co;
    co.domain = domain;
    co.name = "bench";
    Client client(co);
    ClientOptions eo;
    eo.domain = langground::testing::private_domain(1);
    eo.name = "bench-embedded";
    eo.embedded_server = true;
    Client embedded(eo);
    std::printf("langground-bench-dds: %d timed steps per single-env row, %u hardware threads, "
                "server in another process with its default workers\n\n",
                steps, std::thread::hardware_concurrency());
    for (Size s : sizes) {
      const double raw = raw_sim_rate(s, steps);
      std::printf("### %dx%d (simulator alone, step + software render, 1 thread: %.0f steps/s)\n\n",
                  s.w, s.h, raw);
      std::printf("| %-38s | %8s | %8s | %10s | %6s |\n", "mode", "p50 us", "p99 us", "steps/s",
                  "/ sim");
      std::printf("|%s|%s|%s|%s|%s|\n", std::string(40, '-').c_str(), std::string(10, '-').c_str(),
                  std::string(10, '-').c_str(), std::string(12, '-').c_str(),
                  std::string(8, '-').c_str());
      print(Row{"simulator in-process (no DDS)", -1, -1, raw}, raw);
      print(single_env(client, remote.id(), s, steps, "1 env, server process (SHM)"), raw);
      print(single_env(embedded, embedded.embedded_server_id(), s, steps, "1 env, in-process server"), raw);
      print(vector_env(client, remote.id(), s, 16, steps * 2, "VectorEnv 16 envs, server process"), raw);
      print(vector_env(client, remote.id(), s, 64, steps * 4, "VectorEnv 64 envs, server process"), raw);
      std::printf("\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "langground-bench-dds: %s\n", e.what());
    return 1;
  }
  return 0;
}
