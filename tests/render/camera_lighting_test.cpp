// The shared camera model and the lighting model.
#include <gtest/gtest.h>

#include <cmath>

#include "server/render/camera.h"
#include "server/render/lighting.h"
#include "server/sim/kinematics.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

TEST(Camera, ReferenceIntrinsicsScaleWithOutputSize) {
  sim::EpisodeState st = testing::reference_state();
  const Camera ref = make_camera(st, *testing::scenario(), 400, 225);
  EXPECT_DOUBLE_EQ(ref.fx, 150.0);
  EXPECT_DOUBLE_EQ(ref.fy, 180.0);
  EXPECT_DOUBLE_EQ(ref.cx, 200.0);
  EXPECT_DOUBLE_EQ(ref.cy, 112.5);
  const Camera small = make_camera(st, *testing::scenario(), 64, 64);
  EXPECT_DOUBLE_EQ(small.fx, 24.0);
  EXPECT_DOUBLE_EQ(small.fy, 180.0 * 64 / 225);
  const Camera a3c = make_camera(st, *testing::scenario(), 300, 168);
  EXPECT_DOUBLE_EQ(a3c.fx, 112.5);
  EXPECT_DOUBLE_EQ(a3c.cy, 84.0);
}

TEST(Camera, EyeAtAgentWithBob) {
  sim::EpisodeState st = testing::reference_state();
  const Camera still = make_camera(st, *testing::scenario(), 400, 225);
  EXPECT_DOUBLE_EQ(still.x, 128.0);
  EXPECT_DOUBLE_EQ(still.y, 512.0);
  EXPECT_DOUBLE_EQ(still.z, 41.0);
  st.agent.last_move = 6.0;
  st.tic = 26;  // a quarter bob period after tic 21: the bob's crest
  const Camera bob = make_camera(st, *testing::scenario(), 400, 225);
  EXPECT_DOUBLE_EQ(bob.z, sim::eye_z(st.agent, 41.0, 26));
  EXPECT_NE(bob.z, 41.0);
}

TEST(Camera, ProjectsLikeAPinhole) {
  sim::EpisodeState st = testing::reference_state();
  const Camera c = make_camera(st, *testing::scenario(), 400, 225);
  // Facing east: a point 100 ahead and 50 to the south lies right of centre by f_x / 2.
  EXPECT_DOUBLE_EQ(c.forward_of(228, 462), 100.0);
  EXPECT_DOUBLE_EQ(c.right_of(228, 462), 50.0);
  EXPECT_DOUBLE_EQ(c.screen_x(50.0, 100.0), 275.0);
  EXPECT_DOUBLE_EQ(c.screen_y(41.0, 100.0), 112.5);  // eye height: on the horizon
  EXPECT_DOUBLE_EQ(c.screen_y(0.0, 100.0), 112.5 + 180.0 * 41 / 100);
  // Facing north (90 degrees counter-clockwise), "right" is east.
  st.agent.angle = sim::degrees_to_bam(90.0);
  const Camera n = make_camera(st, *testing::scenario(), 400, 225);
  EXPECT_NEAR(n.forward_of(128, 612), 100.0, 1e-9);
  EXPECT_NEAR(n.right_of(178, 612), 50.0, 1e-9);
  const Camera s = n.shifted({0.5, -0.5});
  EXPECT_DOUBLE_EQ(s.cx, n.cx + 0.5);
  EXPECT_DOUBLE_EQ(s.cy, n.cy - 0.5);
}

TEST(Lighting, ShadeAndFakeContrast) {
  EXPECT_DOUBLE_EQ(light_shade(210, SurfaceKind::kFlat), 8.5);
  EXPECT_DOUBLE_EQ(light_shade(210, SurfaceKind::kSprite), 8.5);
  EXPECT_DOUBLE_EQ(light_shade(210, SurfaceKind::kWallConstantY), 12.5);  // light 194
  EXPECT_DOUBLE_EQ(light_shade(210, SurfaceKind::kWallConstantX), 4.5);   // light 226
  EXPECT_DOUBLE_EQ(light_shade(255, SurfaceKind::kWallConstantX), 64 - 267 / 4.0);  // clamped to 255
}

TEST(Lighting, DiminishesWithDepth) {
  // map = floor(shade - min(24, 1280 / depth)), clamped to [0, 31].
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantY, 150.0), 3);   // 12.5 - 8.53
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantY, 171.0), 5);   // 12.5 - 7.49
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantY, 170.0), 4);   // 12.5 - 7.53
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantY, 1e6), 12);
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantX, 256.0), 0);   // 4.5 - 5
  EXPECT_EQ(colormap_index(210, SurfaceKind::kWallConstantX, 1280.0), 3);  // 4.5 - 1
  EXPECT_EQ(colormap_index(210, SurfaceKind::kFlat, 171.6), 1);            // row 155 of the reference
  EXPECT_EQ(colormap_index(210, SurfaceKind::kFlat, 167.7), 0);            // row 156
  EXPECT_EQ(colormap_index(210, SurfaceKind::kSprite, 128.0), 0);
  EXPECT_EQ(colormap_index(210, SurfaceKind::kSprite, 640.0), 6);
  EXPECT_EQ(colormap_index(210, SurfaceKind::kBrightSprite, 1e6), 0);
  EXPECT_EQ(colormap_index(0, SurfaceKind::kFlat, 1e6), 31);   // clamped dark
  EXPECT_EQ(colormap_index(0, SurfaceKind::kFlat, 1.0), 31);    // 61 - 24, clamped
  EXPECT_EQ(colormap_index(100, SurfaceKind::kFlat, 1.0), 12);  // 36 - 24: diminishing is capped
  // Monotone: farther is never brighter.
  for (SurfaceKind k : {SurfaceKind::kWallConstantX, SurfaceKind::kWallConstantY, SurfaceKind::kFlat,
                        SurfaceKind::kSprite}) {
    int last = 0;
    for (double d = 1; d < 5000; d *= 1.05) {
      const int m = colormap_index(160, k, d);
      EXPECT_GE(m, last);
      last = m;
    }
  }
}

}  // namespace
}  // namespace langground::render
