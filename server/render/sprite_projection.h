// Where a camera-facing sprite lands on screen, shared by every render backend so that they place
// sprites identically: which things are drawn, in which order, which pixels a patch covers, how
// its texture steps across them and how it is lit.
//
// A patch spans right offsets [-left_offset, width - left_offset] around its object and heights
// [top_offset - height, top_offset] above the floor, at the object's view depth, so it projects to
// a screen-aligned rectangle; it covers the pixels whose centres lie within it. Placement is in
// double precision with camera.h's sprite sampling phase (kSpritePhase).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "server/render/assets.h"
#include "server/render/camera.h"
#include "server/render/lighting.h"

namespace langground::render {

// Doom skips things closer than MINZ (4 map units) in front of the view plane.
constexpr double kSpriteNearClip = 4.0;

// The patch geometry that placement needs (a Picture's size and offsets).
struct SpritePatch {
  int width = 0, height = 0;
  int left_offset = 0, top_offset = 0;
};

inline SpritePatch sprite_patch(const Picture& p) { return {p.width, p.height, p.left_offset, p.top_offset}; }

struct SpriteProjection {
  double x_left = 0;           // image x of the patch's left edge
  double texels_per_px_x = 0;  // texture u of column x: (x + 0.5 - x_left) * texels_per_px_x
  int i0 = 0, i1 = 0;          // covered columns [i0, i1), clipped to the image
  int j0 = 0, j1 = 0;          // covered rows [j0, j1), clipped to the image
  // Texture v of row j0 and its step per row in 16.16 fixed point (Doom's dc_texturemid /
  // dc_iscale): row y samples v_first + (y - j0) * dv.
  int64_t v_first = 0, dv = 0;

  bool empty() const { return i0 >= i1 || j0 >= j1; }
};

// The placement of `patch` for an object at view-space (right, depth), depth >= kSpriteNearClip,
// standing on the floor at height floor_z, seen by `view` (the unshifted camera of the frame).
// Inline: the software backend calls it for every sprite of every frame.
inline SpriteProjection project_sprite(const Camera& view, double right, double depth, double floor_z,
                                       const SpritePatch& patch) {
  const Camera cam = view.shifted(kSpritePhase);
  SpriteProjection p;
  p.x_left = cam.screen_x(right - patch.left_offset, depth);
  const double x_right = cam.screen_x(right - patch.left_offset + patch.width, depth);
  const double y_top = cam.screen_y(floor_z + patch.top_offset, depth);
  const double y_bottom = y_top + patch.height * cam.fy / depth;
  p.i0 = std::max(0, first_pixel_from(p.x_left));
  p.i1 = std::min(cam.width, first_pixel_from(x_right));
  p.j0 = std::max(0, first_pixel_from(y_top));
  p.j1 = std::min(cam.height, first_pixel_from(y_bottom));
  p.texels_per_px_x = depth / cam.fx;
  const double texels_per_px_y = depth / cam.fy;
  p.v_first = int64_t(std::floor((p.j0 + 0.5 - y_top) * texels_per_px_y * 65536.0));
  p.dv = int64_t(std::llround(texels_per_px_y * 65536.0));
  return p;
}

// The colormap of a sprite frame at view depth `depth` (full-bright frames: colormap 0).
inline int sprite_colormap(int light_level, bool bright, double depth) {
  return colormap_index(light_level, bright ? SurfaceKind::kBrightSprite : SurfaceKind::kSprite, depth);
}

// Painter's order: sorts items[0, n) (each with a `depth`) far to near. Insertion sort: stable
// (equal depths keep their order, i.e. slot order), allocation-free, and a frame has a handful
// of things.
template <class T>
void sort_far_to_near(T* items, size_t n) {
  for (size_t i = 1; i < n; ++i)
    for (size_t j = i; j > 0 && items[j - 1].depth < items[j].depth; --j) std::swap(items[j - 1], items[j]);
}

}  // namespace langground::render
