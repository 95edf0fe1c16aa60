// The CPU backend: a Doom-style column renderer for the benchmark's box room. Walls, floor and
// ceiling are cast per screen column; camera-facing sprites are drawn far to near, clipped by the
// per-column wall depth. Everything goes through the palette and Doom's colormaps (lighting.h), with
// the projection of camera.h, so it matches the EGL backend. Pixels are written as RGB directly
// (palette and colormap folded into one table per light level): no intermediate frame.
//
// A renderer owns all its working memory (allocated once, at construction) and shares only
// immutable assets and the scenario, so one renderer per environment can run in its own thread.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "server/render/assets.h"
#include "server/render/camera.h"
#include "server/render/renderer.h"

namespace langground::render {

// The sprite frame of class `cls` shown at `tic`: frames cycle by their tics starting at tic 0;
// a frame with tics < 0 is shown forever. Returns an index into cls.frames.
int animation_frame(const sim::ObjectClass& cls, int64_t tic);

class SoftwareRenderer final : public Renderer {
 public:
  SoftwareRenderer(std::shared_ptr<const Assets> assets, std::shared_ptr<const sim::Scenario> scenario,
                   int width, int height);

  void render(const sim::EpisodeState& state, uint8_t* rgb) override;
  Backend backend() const override { return Backend::kSoftware; }

  // The view depth of the wall in each column at the last render() (for tests and tools).
  const std::vector<float>& column_depth() const { return wall_depth_; }

 private:
  struct FrameRef {
    const Picture* picture;
    int tics;
    bool bright;
  };
  struct ClassArt {
    std::vector<FrameRef> frames;
  };
  struct VisSprite {
    double depth, right;
    const FrameRef* frame;
  };
  // One screen column's wall: rows [top, bottom), texture column, light, 16.16 texture v stepping.
  struct WallColumn {
    int top, bottom;
    const uint8_t* texels;
    const uint32_t* rgb;
    int64_t v, dv;
  };

  void cast_walls(const Camera& cam);        // per column: depth, rows and texturing of its wall
  void draw_flats(const Camera& cam, uint8_t* rgb);  // per row, spans where walls leave it visible
  void draw_walls(uint8_t* rgb) const;
  void draw_sprite(const Camera& cam, const VisSprite& vs, uint8_t* rgb) const;
  const uint32_t* light_rgb(int colormap) const { return rgb_maps_.data() + 256 * colormap; }

  std::shared_ptr<const Assets> assets_;
  std::shared_ptr<const sim::Scenario> scenario_;
  std::vector<ClassArt> art_;  // by class index
  // palette[colormap[m][i]] packed as R | G << 8 | B << 16, for every colormap m and index i.
  std::vector<uint32_t> rgb_maps_;
  bool wall_height_pow2_ = true;

  // Size-dependent tables, built once.
  // (x + 0.5 - cx) / fx per column and (y + 0.5 - cy) / fy per row, at the wall and flat phases.
  std::vector<double> wall_col_t_, flat_col_t_;
  std::vector<double> wall_row_off_, flat_row_off_;
  // Working memory, reused every frame.
  std::vector<float> wall_depth_;     // per column
  std::vector<WallColumn> walls_;     // per column
  // Per row: the floor / ceiling is visible only within columns [lo, hi) (walls drawn later
  // cover whatever of the span is wall).
  std::vector<int> floor_lo_, floor_hi_, ceiling_lo_, ceiling_hi_;
  std::vector<VisSprite> vis_;
};

}  // namespace langground::render
