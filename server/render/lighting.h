// Doom's sector lighting with distance diminishing, as pure functions of (light level, surface
// kind, view depth), shared by every backend so that they shade identically. A GL shader can
// replicate colormap_index() exactly from the formula below.
//
// The model (32 colormaps, 0 = brightest):
//   light = clamp(light_level + contrast, 0, 255)
//   shade = 64 - (light + 12) / 4                          (real division: x.0, x.25, x.5, x.75)
//   map   = clamp(floor(shade - min(24, kVisibility / depth)), 0, 31)
// where `depth` is the view-space forward distance in map units (the same for every backend and
// every output size) and `contrast` is Doom's fake contrast: -16 for walls of constant y (running
// east-west), +16 for walls of constant x, 0 for floors, ceilings and sprites. Full-bright sprite
// frames always use colormap 0.
//
// Why this form. Vanilla Doom (R_InitLightTables) quantises the same idea into light bands
// (level / 16, contrast +-1 band) and lookup tables: walls and sprites by projected scale,
// map = (15 - band) * 4 - floor(2560 / depth) / 2 ("scalelight"), floors by distance,
// map = (15 - band) * 4 - floor(160 / (floor(depth / 16) + 1)) / 2 ("zlight"). The reference frame
// (ViZDoom, a ZDoom-derived renderer) instead uses the continuous shade above: fitted per pixel on
// reference-easy-reset-400x225.png, the north wall's colormap steps 4->5->6 fall at depths 170.4-171.4
// and 195.9-197.3, i.e. at kVisibility / 7.5 and / 6.5 with kVisibility in [1278, 1282.5], and the
// floor's 0->1 step between rows 155 and 156 agrees. kVisibility = 1280 is vanilla's own constant
// (2560 / 2), so vanilla's scalelight is this formula with the band's half-step dropped. With the
// banded tables the north wall matched 85% of its pixels exactly; with this model 99%.
//
// In GLSL, with uniforms u_shade[kind] = light_shade(light_level, kind) and
// u_vis = vec2(kVisibility, kMaxDiminish):
//   int level = clamp(int(floor(u_shade[kind] - min(u_vis.y, u_vis.x / max(depth, 1e-6)))), 0, 31);
// (bright sprite frames: level 0).
#pragma once

#include <algorithm>
#include <cmath>

namespace langground::render {

enum class SurfaceKind {
  kWallConstantY,  // a wall running east-west (Doom: v1.y == v2.y, darker)
  kWallConstantX,  // a wall running north-south (Doom: v1.x == v2.x, brighter)
  kFlat,           // floor or ceiling
  kSprite,         // a thing, lit by its sector
  kBrightSprite,   // a full-bright thing frame
};

struct LightModel {
  static constexpr int kNumColormaps = 32;
  static constexpr double kVisibility = 1280.0;  // fitted, see above
  static constexpr double kMaxDiminish = 24.0;   // the most that distance darkens (ZDoom MAXLIGHTVIS)
  static constexpr int kFakeContrast = 16;       // light units
};

inline int light_contrast(SurfaceKind kind) {
  if (kind == SurfaceKind::kWallConstantY) return -LightModel::kFakeContrast;
  if (kind == SurfaceKind::kWallConstantX) return LightModel::kFakeContrast;
  return 0;
}

// The colormap before distance diminishing, as a real number of maps.
inline double light_shade(int light_level, SurfaceKind kind) {
  const int light = std::clamp(light_level + light_contrast(kind), 0, 255);
  return 2.0 * LightModel::kNumColormaps - (light + 12) / 4.0;
}

// The colormap (0 = brightest, 31 = darkest) for a surface at view depth `depth` (> 0).
inline int colormap_index(int light_level, SurfaceKind kind, double depth) {
  if (kind == SurfaceKind::kBrightSprite) return 0;
  const double diminish = std::min(LightModel::kMaxDiminish, LightModel::kVisibility / std::max(depth, 1e-6));
  const int map = static_cast<int>(std::floor(light_shade(light_level, kind) - diminish));
  return std::clamp(map, 0, LightModel::kNumColormaps - 1);
}

}  // namespace langground::render
