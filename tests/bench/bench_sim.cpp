// langground-bench-sim: env steps per second (5 tics + one rendered frame) for each render backend
// and frame size, on one thread and on all cores with one env per thread.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "server/render/renderer.h"
#include "server/sim/env.h"

using namespace langground;

namespace {

struct Size {
  int w, h;
};

// Steps one env as fast as possible for `seconds`, resetting at episode end; returns steps/s.
double run_env(render::Backend backend, std::shared_ptr<const render::Assets> assets,
               std::shared_ptr<const sim::Scenario> scenario, Size size, uint64_t seed,
               double seconds) {
  sim::EnvConfig cfg;
  cfg.difficulty = sim::Difficulty::kMedium;
  cfg.seed = seed;
  sim::Env env(scenario, cfg);
  auto renderer = render::make_renderer(backend, assets, scenario, size.w, size.h);
  std::vector<uint8_t> frame(static_cast<size_t>(size.w) * size.h * 3);
  uint64_t lcg = seed * 6364136223846793005ull + 1442695040888963407ull;
  // Warm-up (first frames JIT shaders on GL).
  for (int i = 0; i < 50; ++i) renderer->render(env.state(), frame.data());
  long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int i = 0; i < 256; ++i) {
      if (env.done()) env.reset();
      lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
      env.step(static_cast<int>((lcg >> 33) % 3));
      renderer->render(env.state(), frame.data());
      ++steps;
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return steps / elapsed;
}

double run_parallel(render::Backend backend, std::shared_ptr<const render::Assets> assets,
                    std::shared_ptr<const sim::Scenario> scenario, Size size, int threads,
                    double seconds) {
  std::vector<double> rates(threads, 0.0);
  std::vector<std::thread> pool;
  std::atomic<bool> failed{false};
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        rates[t] = run_env(backend, assets, scenario, size, 1000 + t, seconds);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "thread %d: %s\n", t, e.what());
        failed = true;
      }
    });
  for (auto& th : pool) th.join();
  if (failed) return -1;
  double total = 0;
  for (double r : rates) total += r;
  return total;
}

// Simulator alone (no rendering), for reference.
double run_sim_only(std::shared_ptr<const sim::Scenario> scenario, double seconds) {
  sim::EnvConfig cfg;
  cfg.difficulty = sim::Difficulty::kMedium;
  sim::Env env(scenario, cfg);
  long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int i = 0; i < 4096; ++i, ++steps) {
      if (env.done()) env.reset();
      env.step(i % 3);
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return steps / elapsed;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 1.0;
  std::vector<std::string> backends{"software", "egl"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (a == "--backend" && i + 1 < argc) {
      backends = {argv[++i]};
    } else {
      std::fprintf(stderr, "usage: langground-bench-sim [--seconds S] [--backend software|egl]\n");
      return 2;
    }
  }
  auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  auto assets = render::Assets::load(render::default_wad_path(), *scenario);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("simulator only (no frame): %.0f steps/s on one thread\n\n", run_sim_only(scenario, seconds));
  std::printf("| backend | size | 1 thread steps/s | %d threads steps/s | per core |\n", cores);
  std::printf("|---|---|---|---|---|\n");
  for (const std::string& name : backends) {
    const render::Backend backend = render::parse_backend(name);
    for (Size size : {Size{64, 64}, Size{160, 120}, Size{300, 168}}) {
      double one, all;
      try {
        one = run_env(backend, assets, scenario, size, 1, seconds);
        all = run_parallel(backend, assets, scenario, size, cores, seconds);
      } catch (const std::exception& e) {
        std::printf("| %s | %dx%d | unavailable: %s | | |\n", name.c_str(), size.w, size.h, e.what());
        break;
      }
      std::printf("| %s | %dx%d | %.0f | %.0f | %.0f |\n", name.c_str(), size.w, size.h, one, all,
                  all / cores);
      std::fflush(stdout);
    }
  }
  return 0;
}
