// The sprite placement both backends share (sprite_projection.h), against values worked out by
// hand from camera.h's model.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "server/render/camera.h"
#include "server/render/sprite_projection.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

// TREDA0's size and offsets (see wad_test.cpp).
constexpr SpritePatch kRedTorch{26, 94, 14, 94};

TEST(CameraSpriteProjection, PlacesAPatchWhereThePinholePutsIt) {
  // Eye at (128, 512, 41) facing east; the object 128 straight ahead, standing on the floor (z 0).
  // At the sprite phase cx = 199.9, cy = 112, fx = 150, fy = 180:
  //   x_left = 199.9 - 150 * 14 / 128 = 183.49375, x_right = 199.9 + 150 * 12 / 128 = 213.9625,
  //   y_top = 112 - 180 * (94 - 41) / 128 = 37.46875, y_bottom = y_top + 94 * 180 / 128 = 169.65625.
  const Camera cam = make_camera(testing::reference_state(), *testing::scenario(), 400, 225);
  const SpriteProjection p = project_sprite(cam, 0.0, 128.0, 0.0, kRedTorch);
  EXPECT_DOUBLE_EQ(p.x_left, 183.49375);
  EXPECT_EQ(p.i0, 183);  // first centre at or right of 183.49375: 183.5
  EXPECT_EQ(p.i1, 214);  // last centre left of 213.9625: 213.5
  EXPECT_EQ(p.j0, 37);
  EXPECT_EQ(p.j1, 170);
  EXPECT_DOUBLE_EQ(p.texels_per_px_x, 128.0 / 150.0);
  // v at row 37's centre: (37.5 - 37.46875) * 128 / 180 texels = 1456.4 / 65536; step 128 / 180.
  EXPECT_EQ(p.v_first, 1456);
  EXPECT_EQ(p.dv, 46603);
  EXPECT_FALSE(p.empty());
}

TEST(CameraSpriteProjection, ClipsToTheImageAndIsEmptyOutsideIt) {
  const Camera cam = make_camera(testing::reference_state(), *testing::scenario(), 400, 225);
  // Far to the right: x_left = 199.9 + 150 * 156 / 128 = 382.7125 is on screen, x_right =
  // 199.9 + 150 * 182 / 128 = 413.18... beyond it.
  const SpriteProjection edge = project_sprite(cam, 170.0, 128.0, 0.0, kRedTorch);
  EXPECT_EQ(edge.i0, 383);
  EXPECT_EQ(edge.i1, 400);
  // Near: taller than the image, rows clipped at both ends, v_first starts inside the patch.
  const SpriteProjection near = project_sprite(cam, 0.0, kSpriteNearClip, 0.0, kRedTorch);
  EXPECT_EQ(near.j0, 0);
  EXPECT_EQ(near.j1, 225);
  EXPECT_GT(near.v_first, 0);
  // Wholly left of the view.
  EXPECT_TRUE(project_sprite(cam, -400.0, 128.0, 0.0, kRedTorch).empty());
}

TEST(CameraSpriteProjection, PainterOrderIsFarToNearAndStable) {
  struct Item {
    double depth;
    int slot;
  };
  std::vector<Item> items = {{10, 0}, {30, 1}, {10, 2}, {20, 3}, {30, 4}};
  sort_far_to_near(items.data(), items.size());
  std::vector<int> slots;
  for (const Item& i : items) slots.push_back(i.slot);
  EXPECT_EQ(slots, (std::vector<int>{1, 4, 3, 0, 2}));
}

TEST(CameraSpriteProjection, FirstPixelFromAnEdge) {
  EXPECT_EQ(first_pixel_from(0.0), 0);   // pixel 0's centre 0.5 lies past 0
  EXPECT_EQ(first_pixel_from(0.5), 0);   // a centre exactly on the edge is covered
  EXPECT_EQ(first_pixel_from(0.51), 1);
  EXPECT_EQ(first_pixel_from(-3.2), -3);
}

}  // namespace
}  // namespace langground::render
