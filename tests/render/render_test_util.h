// Shared fixtures for the render tests: the benchmark scenario, its assets (loaded once) and the
// state of the reference frame.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/render/assets.h"
#include "server/render/renderer.h"
#ifdef LANGGROUND_HAVE_EGL
#include "server/render/egl_renderer.h"
#endif
#include "server/sim/env.h"
#include "server/sim/scenario.h"

namespace langground::render::testing {

inline std::shared_ptr<const sim::Scenario> scenario() {
  static const auto s = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  return s;
}

inline std::shared_ptr<const Assets> assets() {
  static const auto a = Assets::load(default_wad_path(), *scenario());
  return a;
}

inline std::string data_path(const std::string& name) { return std::string(LANGGROUND_RENDER_TEST_DATA) + "/" + name; }

// The Easy reset with these classes in slots 0..4 (y = 384 .. 640), agent at (128, 512) facing east.
inline sim::EpisodeState easy_state(const std::vector<std::string>& classes) {
  sim::EpisodeState st;
  st.agent.x = 128;
  st.agent.y = 512;
  st.agent.angle = 0;
  const auto& layout = scenario()->easy;
  for (size_t k = 0; k < classes.size(); ++k) {
    const int c = scenario()->find_class(classes[k]);
    if (c < 0) throw std::invalid_argument("no class " + classes[k]);
    st.objects.push_back({c, 256.0, layout.slot_y[k]});
  }
  return st;
}

// The state of reference-easy-reset-400x225.png.
inline sim::EpisodeState reference_state() {
  return easy_state({"BlueTorch", "ShortRedColumn", "GreenArmor", "TallGreenColumn", "RedCard"});
}

#ifdef LANGGROUND_HAVE_EGL
// An EGL renderer of the benchmark scenario, or null (with the reason in *why) where EGL cannot
// start on this machine.
inline std::unique_ptr<Renderer> egl_renderer_or_null(int w, int h, std::string* why) {
  try {
    return make_egl_renderer(assets(), scenario(), w, h);
  } catch (const std::runtime_error& e) {
    *why = e.what();
    return nullptr;
  }
}

// In a test body: declares `r`, an EGL renderer of w x h, or skips the test where EGL cannot start.
#define REQUIRE_EGL_RENDERER(r, w, h)                                             \
  std::string egl_reason_##r;                                                     \
  auto r = ::langground::render::testing::egl_renderer_or_null(w, h, &egl_reason_##r); \
  if (!r) GTEST_SKIP() << "EGL cannot start here: " << egl_reason_##r
#endif

}  // namespace langground::render::testing
