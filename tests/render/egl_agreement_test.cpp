// The EGL backend draws the same picture as the software backend.
//
// Both compute the same discrete function of the same continuous quantities, with the same
// per-surface sampling phases (camera.h) and light formula (lighting.h): a texel index (wall u/v,
// flat x/y, sprite u/v) and a colormap level (from the view depth) per pixel, then
// palette[colormap[level][index]]. They can differ only where a pixel's texel coordinate or depth
// lies within rounding error of a boundary (texel edge, light step, polygon or sprite edge): GL
// works in float32 per fragment, the software backend in double with Doom-style 16.16 fixed-point
// stepping along wall columns and flat rows. Such a pixel takes its neighbour's texel, so its
// difference can be large, but such pixels are isolated or form 1-pixel lines. They are common
// only in the axis-aligned views from integer positions (the Easy/Medium resets), where whole
// columns or rows sit exactly on texel edges.
//
// Measured on the cases below (Mesa llvmpipe): generic views differ in 0.00-0.86% of pixels; the
// axis-aligned resets in up to 2.2% (whole ceiling rows at integer depths, 400x225), mean absolute
// difference at most 0.29 levels; no case has a 3x3 block of differing pixels. (Sprite rows step
// with the software backend's own 16.16 integers, which removed their coincidences.) The
// tolerance, per case:
//   - at most 3% of pixels differ at all,
//   - mean absolute difference at most 1.0 level per channel,
//   - no 3x3 block where every pixel differs (rounding never makes one; a real error such as a
//     wrong offset, light formula, camera or sprite anchor shifts whole regions and does).
// MismatchIsDetected shows that a one-map-unit step, half a slow turn or a light level one band
// lower fails it. On failure, a
// side-by-side PNG (software | EGL | difference x4) is written to the test temp directory and its
// path printed.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/render/egl_renderer.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/kinematics.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

namespace rt = langground::render::testing;

// See the top of the file.
constexpr double kMaxFractionDiffering = 0.03;
constexpr double kMaxMeanAbsDiff = 1.0;

struct Agreement {
  double frac_differing = 0;  // pixels where any channel differs
  double mean_abs = 0;        // per channel, in levels
  int differing_blocks = 0;   // 3x3 blocks where every pixel differs
};

Agreement compare(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w, int h) {
  Agreement r;
  std::vector<uint8_t> differs(size_t(w) * h);
  long long sum = 0, count = 0;
  for (int i = 0; i < w * h; ++i) {
    int d = 0;
    for (int c = 0; c < 3; ++c) {
      const int e = std::abs(int(a[3 * i + c]) - int(b[3 * i + c]));
      sum += e;
      d = std::max(d, e);
    }
    differs[i] = d > 0;
    count += d > 0;
  }
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = differs[(y + dy) * w + x + dx];
      r.differing_blocks += all;
    }
  }
  r.frac_differing = double(count) / (w * h);
  r.mean_abs = double(sum) / (3.0 * w * h);
  return r;
}

std::string write_side_by_side(const std::string& name, const std::vector<uint8_t>& sw,
                               const std::vector<uint8_t>& gl, int w, int h) {
  cv::Mat out(h, 3 * w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = 3 * (size_t(y) * w + x);
      for (int c = 0; c < 3; ++c) {  // OpenCV stores BGR
        out.at<cv::Vec3b>(y, x)[2 - c] = sw[i + c];
        out.at<cv::Vec3b>(y, w + x)[2 - c] = gl[i + c];
        out.at<cv::Vec3b>(y, 2 * w + x)[2 - c] =
            uint8_t(std::min(255, 4 * std::abs(int(sw[i + c]) - int(gl[i + c]))));
      }
    }
  }
  const std::string path = ::testing::TempDir() + "egl_agreement_" + name + ".png";
  cv::imwrite(path, out);
  return path;
}

struct Case {
  std::string name;
  sim::EpisodeState state;
};

sim::EpisodeState after_steps(sim::Difficulty d, uint64_t seed, const std::vector<int>& actions) {
  sim::EnvConfig cfg;
  cfg.difficulty = d;
  sim::Env env(rt::scenario(), cfg);
  env.reset(seed);
  for (int a : actions) {
    if (env.done()) break;
    env.step(a);
  }
  return env.state();
}

std::vector<Case> cases() {
  using D = sim::Difficulty;
  std::vector<Case> c;
  c.push_back({"reference_easy_reset", rt::reference_state()});
  for (int64_t tic : {3, 9, 14, 23}) {  // torch and key animation frames
    sim::EpisodeState s = rt::reference_state();
    s.tic = tic;
    c.push_back({"reference_tic" + std::to_string(tic), s});
  }
  c.push_back({"easy_seed1_reset", after_steps(D::kEasy, 1, {})});
  c.push_back({"easy_seed2_forward3", after_steps(D::kEasy, 2, {2, 2, 2})});
  c.push_back({"easy_seed3_turns", after_steps(D::kEasy, 3, {0, 0, 0, 2, 1})});
  c.push_back({"medium_seed4_reset", after_steps(D::kMedium, 4, {})});
  c.push_back({"medium_seed5_mixed", after_steps(D::kMedium, 5, {1, 1, 2, 2, 0, 2})});
  for (uint64_t seed : {6, 7, 8}) {
    c.push_back({"hard_seed" + std::to_string(seed), after_steps(D::kHard, seed, {})});
  }
  c.push_back({"hard_seed9_walk", after_steps(D::kHard, 9, {2, 2, 0, 0, 2, 2, 2})});
  // Close to the walls, looking into corners (steep wall angles, near light bands).
  sim::EpisodeState corner = rt::reference_state();
  corner.agent.x = 24;
  corner.agent.y = 340;
  corner.agent.angle = sim::degrees_to_bam(225);
  c.push_back({"south_west_corner", corner});
  corner.agent.x = 364;
  corner.agent.y = 690;
  corner.agent.angle = sim::degrees_to_bam(37);
  c.push_back({"north_east_corner", corner});
  // Amid the objects, some beside and some behind the camera.
  sim::EpisodeState amid = rt::reference_state();
  amid.agent.x = 250;
  amid.agent.y = 470;
  amid.agent.angle = sim::degrees_to_bam(100);
  amid.tic = 31;
  c.push_back({"amid_objects", amid});
  return c;
}

class EglAgreement : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(EglAgreement, MatchesTheSoftwareBackend) {
  const auto [w, h] = GetParam();
  REQUIRE_EGL_RENDERER(gl, w, h);
  auto sw = make_renderer(Backend::kSoftware, rt::assets(), rt::scenario(), w, h);
  std::vector<uint8_t> a(size_t(w) * h * 3), b(a.size());
  double worst_frac = 0, worst_mean = 0;
  for (const Case& c : cases()) {
    sw->render(c.state, a.data());
    gl->render(c.state, b.data());
    const Agreement r = compare(a, b, w, h);
    worst_frac = std::max(worst_frac, r.frac_differing);
    worst_mean = std::max(worst_mean, r.mean_abs);
    std::printf("  %-22s %dx%d: %6.3f%% differ, mean abs %.3f, %d full 3x3 blocks\n",
                c.name.c_str(), w, h, 100 * r.frac_differing, r.mean_abs, r.differing_blocks);
    const bool ok = r.frac_differing <= kMaxFractionDiffering && r.mean_abs <= kMaxMeanAbsDiff &&
                    r.differing_blocks == 0;
    std::string where;
    if (!ok) {
      where = write_side_by_side(c.name + "_" + std::to_string(w) + "x" + std::to_string(h), a,
                                 b, w, h);
    }
    EXPECT_TRUE(ok) << c.name << " at " << w << "x" << h << ": " << 100 * r.frac_differing
                    << "% of pixels differ, mean abs diff " << r.mean_abs << ", "
                    << r.differing_blocks << " fully differing 3x3 blocks; side by side: " << where;
  }
  std::printf("%dx%d: worst case %.3f%% of pixels differ, worst mean abs diff %.4f\n", w, h,
              100 * worst_frac, worst_mean);
}

INSTANTIATE_TEST_SUITE_P(Sizes, EglAgreement,
                         ::testing::Values(std::make_pair(64, 64), std::make_pair(160, 120),
                                           std::make_pair(300, 168), std::make_pair(400, 225)),
                         [](const auto& info) {
                           return std::to_string(info.param.first) + "x" +
                                  std::to_string(info.param.second);
                         });

// The comparison is sharp enough to catch a real mistake: the same state seen from one map unit
// further back, or half a turn-tic rotated, fails it.
TEST(EglAgreementSensitivity, MismatchIsDetected) {
  const int w = 160, h = 120;
  REQUIRE_EGL_RENDERER(gl, w, h);
  auto sw = make_renderer(Backend::kSoftware, rt::assets(), rt::scenario(), w, h);
  std::vector<uint8_t> a(size_t(w) * h * 3), b(a.size());
  const sim::EpisodeState s = rt::reference_state();
  sw->render(s, a.data());
  sim::EpisodeState moved = s;
  moved.agent.x -= 1.0;
  gl->render(moved, b.data());
  const Agreement shifted = compare(a, b, w, h);
  EXPECT_GT(shifted.differing_blocks, 0) << 100 * shifted.frac_differing << "% differ";
  sim::EpisodeState turned = s;
  turned.agent.angle = sim::Kinematics::kSlowTurn / 2;
  gl->render(turned, b.data());
  const Agreement rotated = compare(a, b, w, h);
  EXPECT_GT(rotated.differing_blocks, 0) << 100 * rotated.frac_differing << "% differ";
  // A light level 16 units (one Doom light band) lower.
  auto darker = std::make_shared<sim::Scenario>(*rt::scenario());
  darker->room.light_level -= 16;
  auto gl_dark = make_egl_renderer(rt::assets(), darker, w, h);
  gl_dark->render(s, b.data());
  const Agreement dark = compare(a, b, w, h);
  EXPECT_GT(dark.differing_blocks, 0) << 100 * dark.frac_differing << "% differ";
  EXPECT_GT(dark.frac_differing, kMaxFractionDiffering);
}

}  // namespace
}  // namespace langground::render
