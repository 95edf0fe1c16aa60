// The software renderer allocates nothing on the heap per frame. Global operator new is replaced
// to count allocations, so this test has its own executable (render_alloc_tests).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "server/render/software_renderer.h"
#include "server/sim/kinematics.h"
#include "tests/render/render_test_util.h"

namespace {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace langground::render {
namespace {

TEST(SoftwareRenderer, NoHeapAllocationPerFrame) {
  for (auto [w, h] : {std::pair{64, 64}, {300, 168}}) {
    SoftwareRenderer r(testing::assets(), testing::scenario(), w, h);
    std::vector<uint8_t> rgb(size_t(w) * h * 3);
    sim::EpisodeState st = testing::reference_state();
    r.render(st, rgb.data());  // warm-up
    g_allocs = 0;
    g_count_allocs = true;
    for (int i = 0; i < 50; ++i) {
      st.tic = i;
      st.agent.angle = sim::degrees_to_bam(3.0 * i);
      r.render(st, rgb.data());
    }
    g_count_allocs = false;
    EXPECT_EQ(g_allocs.load(), 0) << w << "x" << h;
  }
  // The counter works: an allocation while counting is seen.
  g_allocs = 0;
  g_count_allocs = true;
  auto* probe = new std::vector<int>(10);
  g_count_allocs = false;
  delete probe;
  EXPECT_GT(g_allocs.load(), 0);
}

}  // namespace
}  // namespace langground::render
