// render() of the EGL backend allocates nothing on the heap. Its own executable: it replaces the
// global operator new to count allocations made by the calling thread while counting is on.
//
// The driver compiles shader variants lazily on the first frames of a new kind (and LLVM, which
// does that, allocates with operator new), so the states are rendered once to warm up and then
// again while counting.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <stdexcept>
#include <vector>

#include "server/render/egl_renderer.h"
#include "server/sim/env.h"
#include "tests/render/render_test_util.h"

// GCC pairs the std::free below with the operator new call sites it inlines and warns; the pair
// is in fact malloc/free, as defined here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
thread_local bool counting = false;
thread_local long allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (counting) ++allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& tag) noexcept {
  return operator new(n, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace langground::render {
namespace {

namespace rt = langground::render::testing;

TEST(EglRendererAllocation, RenderAllocatesNothing) {
  REQUIRE_EGL_RENDERER(r, 160, 120);
  // Several kinds of frame: objects in view, none in view, near and far, animated.
  std::vector<sim::EpisodeState> states;
  sim::EnvConfig cfg;
  cfg.difficulty = sim::Difficulty::kHard;
  sim::Env env(rt::scenario(), cfg);
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    env.reset(seed);
    states.push_back(env.state());
    for (int a : {2, 2, 0, 0, 0, 2}) {
      if (env.done()) break;
      env.step(a);
      states.push_back(env.state());
    }
  }
  std::vector<uint8_t> rgb(160 * 120 * 3);
  for (const auto& s : states) r->render(s, rgb.data());  // warm-up
  allocations = 0;
  counting = true;
  for (const auto& s : states) r->render(s, rgb.data());
  counting = false;
  EXPECT_EQ(allocations, 0) << "over " << states.size() << " frames";
  // The counter works: the test's own allocation is seen.
  counting = true;
  auto* probe = new std::vector<int>(8);
  counting = false;
  delete probe;
  EXPECT_GT(allocations, 0);
}

}  // namespace
}  // namespace langground::render
