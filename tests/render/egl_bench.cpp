// egl_render_bench: frames per second of render() (draw + read back into the caller's RGB buffer)
// for the EGL and software backends, single thread, at the benchmark's sizes.
//
//   egl_render_bench [--frames N] [--sizes 64x64,160x120,300x168] [--backends egl,software]
//
// The states are about 200 frames of Medium episodes (many seeds) driven forward and turning, so
// sprites, walls and flats all change; they are prepared before timing. The first 50 frames of
// each run are warm-up (the driver compiles shader variants lazily) and are not timed. Besides
// wall-clock frames/s it prints frames per CPU-second of the rendering thread, which other load on
// a shared machine barely affects (with LP_NUM_THREADS=0 llvmpipe rasterises in this thread).
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/scenario.h"

namespace {

using namespace langground;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, sep)) parts.push_back(item);
  return parts;
}

std::vector<sim::EpisodeState> make_states(std::shared_ptr<const sim::Scenario> scenario) {
  std::vector<sim::EpisodeState> states;
  sim::EnvConfig cfg;
  cfg.difficulty = sim::Difficulty::kMedium;
  sim::Env env(scenario, cfg);
  const int pattern[] = {2, 2, 0, 2, 1, 1, 2, 0, 2, 2};
  for (uint64_t seed = 1; states.size() < 200; ++seed) {
    env.reset(seed);
    states.push_back(env.state());
    for (int a : pattern) {
      if (env.done()) break;
      env.step(a);
      states.push_back(env.state());
    }
  }
  return states;
}

// CPU time of the calling thread: with LP_NUM_THREADS=0 llvmpipe rasterises in this thread, so
// this is the cost of a frame independent of other load on the machine.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 2000;
  std::string sizes = "64x64,160x120,300x168";
  std::string backends = "egl,software";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--frames") frames = std::atoi(value.c_str());
    else if (flag == "--sizes") sizes = value;
    else if (flag == "--backends") backends = value;
    else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  if (frames <= 0) {
    std::fprintf(stderr, "--frames must be positive\n");
    return 2;
  }
  try {
    auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
    auto assets = render::Assets::load(render::default_wad_path(), *scenario);
    const std::vector<sim::EpisodeState> states = make_states(scenario);
    const char* lp = std::getenv("LP_NUM_THREADS");
    std::printf("states %zu, frames per run %d, LP_NUM_THREADS at start: %s\n", states.size(),
                frames, lp ? lp : "(unset)");
    for (const std::string& b : split(backends, ',')) {
      const render::Backend backend = render::parse_backend(b);
      for (const std::string& size : split(sizes, ',')) {
        const auto wh = split(size, 'x');
        if (wh.size() != 2) throw std::invalid_argument("bad size '" + size + "'");
        const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
        auto r = render::make_renderer(backend, assets, scenario, w, h);
        std::vector<uint8_t> rgb(size_t(w) * h * 3);
        for (int i = 0; i < 50; ++i) r->render(states[i % states.size()], rgb.data());
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = thread_cpu_seconds();
        for (int i = 0; i < frames; ++i) r->render(states[i % states.size()], rgb.data());
        const double cpu = thread_cpu_seconds() - c0;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%-8s %4dx%-4d %9.0f frames/s wall (%.1f us/frame), %9.0f per CPU-second of "
                    "this thread\n",
                    b.c_str(), w, h, frames / s, 1e6 * s / frames, frames / cpu);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "egl_render_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
