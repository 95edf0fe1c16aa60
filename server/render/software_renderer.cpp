#include "server/render/software_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "server/render/lighting.h"
#include "server/render/sprite_projection.h"

namespace langground::render {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative nudge of plane distances that only decides exact texel-boundary ties (see draw_flats).
constexpr double kPlaneTieBias = 1e-9;
// v modulo n in [0, n) (n > 0), also for negative v.
inline int wrap(int v, int n) {
  const int r = v % n;
  return r < 0 ? r + n : r;
}

}  // namespace

int animation_frame(const sim::ObjectClass& cls, int64_t tic) {
  const auto& frames = cls.frames;
  if (frames.size() <= 1 || tic < 0) return 0;
  int64_t cycle = 0;
  bool holds = false;  // a frame with tics < 0 ends the sequence: play once, then stay on it
  for (const sim::SpriteFrame& f : frames) {
    if (f.tics < 0) holds = true;
    else cycle += f.tics;
  }
  if (!holds && cycle <= 0) return 0;
  int64_t phase = holds ? tic : tic % cycle;
  for (size_t k = 0; k < frames.size(); ++k) {
    if (frames[k].tics < 0 || phase < frames[k].tics) return int(k);
    phase -= frames[k].tics;
  }
  return int(frames.size()) - 1;
}

SoftwareRenderer::SoftwareRenderer(std::shared_ptr<const Assets> assets,
                                   std::shared_ptr<const sim::Scenario> scenario, int width,
                                   int height)
    : Renderer(width, height), assets_(std::move(assets)), scenario_(std::move(scenario)) {
  if (!assets_ || !scenario_) throw std::invalid_argument("software renderer: assets and scenario are required");
  if (width < kMinSize || width > kMaxSize || height < kMinSize || height > kMaxSize)
    throw std::invalid_argument("software renderer: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside [" + std::to_string(kMinSize) + ", " +
                                std::to_string(kMaxSize) + "]");
  if (assets_->colormaps.size() < 256 * LightModel::kNumColormaps)
    throw std::invalid_argument("software renderer: assets from '" + assets_->wad_path + "' have no colormaps");
  if (assets_->wall.width <= 0 || assets_->wall.height <= 0)
    throw std::invalid_argument("software renderer: assets from '" + assets_->wad_path + "' have no wall texture");

  for (const sim::ObjectClass& cls : scenario_->classes) {
    if (cls.frames.empty()) throw std::invalid_argument("software renderer: class '" + cls.name + "' has no frames");
    ClassArt art;
    for (const sim::SpriteFrame& f : cls.frames)
      art.frames.push_back({&assets_->sprite(sprite_lump(cls, f)), f.tics, f.bright});
    art_.push_back(std::move(art));
  }

  const Camera cam = make_camera(sim::EpisodeState{}, *scenario_, width, height);
  const Camera wall = cam.shifted(kWallPhase), flat = cam.shifted(kFlatPhase);
  wall_col_t_.resize(width);
  flat_col_t_.resize(width);
  for (int x = 0; x < width; ++x) {
    wall_col_t_[x] = (x + 0.5 - wall.cx) / wall.fx;
    flat_col_t_[x] = (x + 0.5 - flat.cx) / flat.fx;
  }
  wall_row_off_.resize(height);
  flat_row_off_.resize(height);
  for (int y = 0; y < height; ++y) {
    wall_row_off_[y] = (y + 0.5 - wall.cy) / wall.fy;
    flat_row_off_[y] = (y + 0.5 - flat.cy) / flat.fy;
  }

  wall_depth_.assign(width, 0.f);
  walls_.assign(width, WallColumn{});
  floor_lo_.assign(height, 0);
  floor_hi_.assign(height, 0);
  ceiling_lo_.assign(height, 0);
  ceiling_hi_.assign(height, 0);
  vis_.reserve(64);
  rgb_maps_.resize(256 * LightModel::kNumColormaps);
  for (int m = 0; m < LightModel::kNumColormaps; ++m)
    for (int i = 0; i < 256; ++i) {
      const Rgb& c = assets_->palette[assets_->colormap(m)[i]];
      rgb_maps_[256 * m + i] = uint32_t(c[0]) | uint32_t(c[1]) << 8 | uint32_t(c[2]) << 16;
    }
  wall_height_pow2_ = (assets_->wall.height & (assets_->wall.height - 1)) == 0;
}

void SoftwareRenderer::render(const sim::EpisodeState& state, uint8_t* rgb) {
  const Camera cam = make_camera(state, *scenario_, width_, height_);
  cast_walls(cam);
  draw_flats(cam, rgb);
  draw_walls(rgb);

  vis_.clear();
  for (const sim::PlacedObject& o : state.objects) {
    if (o.class_index < 0 || o.class_index >= int(art_.size()))
      throw std::out_of_range("software renderer: object class index " + std::to_string(o.class_index) +
                              " outside the scenario's " + std::to_string(art_.size()) + " classes");
    const double depth = cam.forward_of(o.x, o.y);
    if (depth < kSpriteNearClip) continue;
    const sim::ObjectClass& cls = scenario_->classes[o.class_index];
    const FrameRef* f = &art_[o.class_index].frames[animation_frame(cls, state.tic)];
    vis_.push_back({depth, cam.right_of(o.x, o.y), f});
  }
  sort_far_to_near(vis_.data(), vis_.size());
  for (const VisSprite& vs : vis_) draw_sprite(cam, vs, rgb);
}

void SoftwareRenderer::cast_walls(const Camera& cam) {
  const sim::Room& room = scenario_->room;
  const int W = width_, H = height_;
  const double ceil_h = room.ceiling_z - cam.z, floor_h = cam.z - room.floor_z;
  const Picture& tex = assets_->wall;
  const double wall_cy = cam.cy + kWallPhase.dy;

  for (int x = 0; x < W; ++x) {
    // Ray direction scaled so that its view-forward component is 1: the point at parameter s is at
    // view depth s.
    const double t = wall_col_t_[x];
    const double dx = cam.cos_yaw + t * cam.sin_yaw, dy = cam.sin_yaw - t * cam.cos_yaw;
    const double sx = dx > 0 ? (room.x1 - cam.x) / dx : dx < 0 ? (room.x0 - cam.x) / dx : kInf;
    const double sy = dy > 0 ? (room.y1 - cam.y) / dy : dy < 0 ? (room.y0 - cam.y) / dy : kInf;
    const double s = std::max(std::min(sx, sy), 1e-3);
    const double hx = cam.x + s * dx, hy = cam.y + s * dy;
    // Texture u along Doom's clockwise linedefs (right side facing into the room).
    double u;
    SurfaceKind kind;
    if (sx <= sy) {
      kind = SurfaceKind::kWallConstantX;
      u = dx > 0 ? room.y1 - hy : hy - room.y0;  // east wall runs south, west wall runs north
    } else {
      kind = SurfaceKind::kWallConstantY;
      u = dy > 0 ? hx - room.x0 : room.x1 - hx;  // north wall runs east, south wall runs west
    }
    wall_depth_[x] = float(s);
    WallColumn& c = walls_[x];
    c.texels = tex.index.data() + size_t(wrap(int(std::floor(u)), tex.width)) * tex.height;
    c.rgb = light_rgb(colormap_index(room.light_level, kind, s));
    const double y_top = wall_cy - cam.fy * ceil_h / s;
    const double y_bot = wall_cy + cam.fy * floor_h / s;
    c.top = std::clamp(first_pixel_from(y_top), 0, H);
    c.bottom = std::clamp(first_pixel_from(y_bot), c.top, H);
    // Top-pegged: v = (ceiling - z) mod height, z at the row centre, in 16.16 fixed point.
    const double v0 = ceil_h + wall_row_off_[std::min(c.top, H - 1)] * s;
    c.v = int64_t(std::floor(v0 * 65536.0)) + (int64_t(tex.height) << 24);
    c.dv = int64_t(std::llround(s / cam.fy * 65536.0));
  }

  // Visible flat spans per row: pixel (x, y) is ceiling iff y < top[x] and floor iff
  // y >= bottom[x]; collect the extreme columns per boundary row, then sweep.
  for (int y = 0; y < H; ++y) {
    floor_lo_[y] = ceiling_lo_[y] = W;
    floor_hi_[y] = ceiling_hi_[y] = 0;
  }
  for (int x = 0; x < W; ++x) {
    const WallColumn& c = walls_[x];
    if (c.bottom < H) {
      floor_lo_[c.bottom] = std::min(floor_lo_[c.bottom], x);
      floor_hi_[c.bottom] = std::max(floor_hi_[c.bottom], x + 1);
    }
    if (c.top > 0) {
      ceiling_lo_[c.top - 1] = std::min(ceiling_lo_[c.top - 1], x);
      ceiling_hi_[c.top - 1] = std::max(ceiling_hi_[c.top - 1], x + 1);
    }
  }
  for (int y = 1; y < H; ++y) {
    floor_lo_[y] = std::min(floor_lo_[y], floor_lo_[y - 1]);
    floor_hi_[y] = std::max(floor_hi_[y], floor_hi_[y - 1]);
  }
  for (int y = H - 2; y >= 0; --y) {
    ceiling_lo_[y] = std::min(ceiling_lo_[y], ceiling_lo_[y + 1]);
    ceiling_hi_[y] = std::max(ceiling_hi_[y], ceiling_hi_[y + 1]);
  }
}

namespace {

inline void put3(uint8_t* p, uint32_t c) {
  const uint16_t rg = uint16_t(c);
  std::memcpy(p, &rg, 2);
  p[2] = uint8_t(c >> 16);
}

// One row of a flat over columns [lo, hi): the map point moves linearly along the row; texel
// (floor(x) & 63, floor(-y) & 63) in 16.16 fixed point modulo 2^32 (only the low 6 integer bits
// matter). 4-byte stores, each overwriting the next pixel's first byte before it is written; the
// span's last pixel is stored exactly.
inline uint32_t flat_texel(uint32_t u, uint32_t v) { return ((v >> 10) & (63u << 6)) | ((u >> 16) & 63u); }

inline void flat_span(uint8_t* row, int lo, int hi, uint32_t u, uint32_t v, uint32_t du, uint32_t dv,
                      const uint8_t* flat, const uint32_t* rgb) {
  uint8_t* p = row + 3 * size_t(lo);
  int n = hi - lo - 1;  // all but the last pixel
#if defined(__SSE2__)
  // Texel indices four at a time (the lookups stay scalar).
  if (n >= 4) {
    __m128i vu = _mm_setr_epi32(int(u), int(u + du), int(u + 2 * du), int(u + 3 * du));
    __m128i vv = _mm_setr_epi32(int(v), int(v + dv), int(v + 2 * dv), int(v + 3 * dv));
    const __m128i su = _mm_set1_epi32(int(4 * du)), sv = _mm_set1_epi32(int(4 * dv));
    const __m128i mask_v = _mm_set1_epi32(63 << 6), mask_u = _mm_set1_epi32(63);
    alignas(16) uint32_t ix[4];
    for (; n >= 4; n -= 4, p += 12) {
      const __m128i t = _mm_or_si128(_mm_and_si128(_mm_srli_epi32(vv, 10), mask_v),
                                     _mm_and_si128(_mm_srli_epi32(vu, 16), mask_u));
      _mm_store_si128(reinterpret_cast<__m128i*>(ix), t);
      vu = _mm_add_epi32(vu, su);
      vv = _mm_add_epi32(vv, sv);
      const uint32_t c0 = rgb[flat[ix[0]]], c1 = rgb[flat[ix[1]]], c2 = rgb[flat[ix[2]]], c3 = rgb[flat[ix[3]]];
      std::memcpy(p, &c0, 4);
      std::memcpy(p + 3, &c1, 4);
      std::memcpy(p + 6, &c2, 4);
      std::memcpy(p + 9, &c3, 4);
    }
    u = uint32_t(_mm_cvtsi128_si32(vu));
    v = uint32_t(_mm_cvtsi128_si32(vv));
  }
#endif
  for (; n > 0; --n, u += du, v += dv, p += 3) {
    const uint32_t c = rgb[flat[flat_texel(u, v)]];
    std::memcpy(p, &c, 4);
  }
  put3(p, rgb[flat[flat_texel(u, v)]]);
}

}  // namespace

void SoftwareRenderer::draw_flats(const Camera& cam, uint8_t* rgb) {
  const sim::Room& room = scenario_->room;
  const int W = width_, H = height_;
  const double dt = 1.0 / cam.fx;
  for (int y = 0; y < H; ++y) {
    for (int plane = 0; plane < 2; ++plane) {
      const bool is_floor = plane == 0;
      const int lo = is_floor ? floor_lo_[y] : ceiling_lo_[y];
      const int hi = is_floor ? floor_hi_[y] : ceiling_hi_[y];
      if (lo >= hi) continue;
      // A row of a plane is at one view depth (Doom's spans), so one colormap.
      const double h = is_floor ? cam.z - room.floor_z : room.ceiling_z - cam.z;
      const double off = std::max(std::abs(flat_row_off_[y]), 1e-9);
      // Where a row's map point falls exactly on a texel boundary (rows at whole-unit distances, common
      // at 400x225), the reference engine's fixed-point plane distance ends up a hair short for the
      // ceiling (all 7 such rows of the reference frame) and mostly a hair long for the floor (5 of
      // 7 rows); break such ties the same way.
      const double d = std::max(h, 0.0) / off * (is_floor ? 1.0 + kPlaneTieBias : 1.0 - kPlaneTieBias);
      const uint32_t* light = light_rgb(colormap_index(room.light_level, SurfaceKind::kFlat, d));
      const uint8_t* flat = is_floor ? assets_->floor.index.data() : assets_->ceiling.index.data();
      const double t0 = flat_col_t_[lo];
      const double px = cam.x + d * (cam.cos_yaw + t0 * cam.sin_yaw);
      const double py = cam.y + d * (cam.sin_yaw - t0 * cam.cos_yaw);
      const uint32_t u = uint32_t(int64_t(std::floor(px * 65536.0)));
      const uint32_t v = uint32_t(int64_t(std::floor(-py * 65536.0)));
      const uint32_t du = uint32_t(std::llround(d * dt * cam.sin_yaw * 65536.0));
      const uint32_t dv = uint32_t(std::llround(d * dt * cam.cos_yaw * 65536.0));
      flat_span(rgb + 3 * size_t(y) * W, lo, hi, u, v, du, dv, flat, light);
    }
  }
}

void SoftwareRenderer::draw_walls(uint8_t* rgb) const {
  const int W = width_;
  const size_t stride = 3 * size_t(W);
  const int tex_h = assets_->wall.height, hmask = tex_h - 1;
  for (int x = 0; x < W; ++x) {
    // Locals, so that the byte stores (which may alias anything) do not force reloads.
    const WallColumn c = walls_[x];
    const uint8_t* const texels = c.texels;
    const uint32_t* const light = c.rgb;
    const int64_t dv = c.dv;
    uint8_t* p = rgb + c.top * stride + 3 * size_t(x);
    int64_t v = c.v;
    // A 4-byte store also overwrites the right neighbour's first byte: allowed only in rows where
    // that neighbour is wall too (drawn next); elsewhere, and in the last column, exact stores.
    int wide_lo = c.top, wide_hi = c.top;
    if (x + 1 < W) {
      wide_lo = std::clamp(walls_[x + 1].top, c.top, c.bottom);
      wide_hi = std::clamp(walls_[x + 1].bottom, wide_lo, c.bottom);
    }
    auto texel = [&](int64_t vv) { return light[texels[wall_height_pow2_ ? (vv >> 16) & hmask : (vv >> 16) % tex_h]]; };
    int y = c.top;
    for (; y < wide_lo; ++y, v += dv, p += stride) put3(p, texel(v));
    if (wall_height_pow2_) {
      for (; y < wide_hi; ++y, v += dv, p += stride) {
        const uint32_t col = light[texels[(v >> 16) & hmask]];
        std::memcpy(p, &col, 4);
      }
    } else {
      for (; y < wide_hi; ++y, v += dv, p += stride) {
        const uint32_t col = light[texels[(v >> 16) % tex_h]];
        std::memcpy(p, &col, 4);
      }
    }
    for (; y < c.bottom; ++y, v += dv, p += stride) put3(p, texel(v));
  }
}

void SoftwareRenderer::draw_sprite(const Camera& cam, const VisSprite& vs, uint8_t* rgb) const {
  const Picture& pic = *vs.frame->picture;
  const sim::Room& room = scenario_->room;
  const SpriteProjection sp = project_sprite(cam, vs.right, vs.depth, room.floor_z, sprite_patch(pic));
  if (sp.empty()) return;

  const uint32_t* light = light_rgb(sprite_colormap(room.light_level, vs.frame->bright, vs.depth));
  const int64_t dv = sp.dv;
  const float sf = float(vs.depth);
  const size_t stride = 3 * size_t(width_);
  const int last = pic.height - 1;
  for (int x = sp.i0; x < sp.i1; ++x) {
    if (wall_depth_[x] <= sf) continue;  // behind the wall in this column
    const int u = std::clamp(int((x + 0.5 - sp.x_left) * sp.texels_per_px_x), 0, pic.width - 1);
    const uint8_t* const col = pic.index.data() + size_t(u) * pic.height;
    const uint8_t* const opq = pic.opaque.data() + size_t(u) * pic.height;
    uint8_t* p = rgb + sp.j0 * stride + 3 * size_t(x);
    int64_t v = sp.v_first;
    for (int y = sp.j0; y < sp.j1; ++y, v += dv, p += stride) {
      const int tv = std::min(int(v >> 16), last);
      if (opq[tv]) put3(p, light[col[tv]]);
    }
  }
}

}  // namespace langground::render
