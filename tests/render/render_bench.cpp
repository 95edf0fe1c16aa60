// Single-thread throughput of the software renderer: render_bench [frames] [WxH ...]
// Renders the reference Easy state while the agent turns (a new view every frame).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "server/render/renderer.h"
#include "server/sim/kinematics.h"
#include "tests/render/render_test_util.h"

using namespace langground;

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 20000;
  std::vector<std::pair<int, int>> sizes;
  for (int i = 2; i < argc; ++i) {
    int w = 0, h = 0;
    if (std::sscanf(argv[i], "%dx%d", &w, &h) != 2) {
      std::fprintf(stderr, "render_bench: bad size '%s' (expected WxH)\n", argv[i]);
      return 2;
    }
    sizes.push_back({w, h});
  }
  if (sizes.empty()) sizes = {{64, 64}, {300, 168}, {400, 225}};
  sim::EpisodeState st = render::testing::reference_state();
  for (auto [w, h] : sizes) {
    auto r = render::make_renderer(render::Backend::kSoftware, render::testing::assets(),
                                   render::testing::scenario(), w, h);
    std::vector<uint8_t> rgb(size_t(w) * h * 3);
    unsigned checksum = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      st.agent.angle = sim::degrees_to_bam(-60.0 + 120.0 * (f % 360) / 360.0);
      st.tic = f;
      r->render(st, rgb.data());
      checksum += rgb[(f * 7919) % rgb.size()];
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%4dx%-4d %8.0f frames/s  (%d frames, %.3f s, checksum %u)\n", w, h, frames / secs, frames, secs,
                checksum);
  }
  return 0;
}
