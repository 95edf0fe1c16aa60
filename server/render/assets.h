// Art for one scenario, read from a Doom WAD: palette, colormaps, the wall texture, the floor and
// ceiling flats and every sprite frame the scenario's classes use. Immutable once loaded, so any
// number of renderers (and threads) can share one instance.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "server/sim/scenario.h"

namespace langground::render {

using Rgb = std::array<uint8_t, 3>;

// A palette-indexed picture (wall texture or sprite patch), stored column-major:
// texel (x, y) is index[x * height + y]; opaque[...] is 0 where the patch has no post.
struct Picture {
  int width = 0, height = 0;
  int left_offset = 0, top_offset = 0;  // patch offsets (sprite anchor)
  std::vector<uint8_t> index;
  std::vector<uint8_t> opaque;
};

// A 64x64 flat, row-major: texel (u, v) is index[v * 64 + u].
struct Flat {
  std::array<uint8_t, 64 * 64> index{};
};

struct Assets {
  std::string wad_path;
  std::array<Rgb, 256> palette{};            // PLAYPAL 0
  std::vector<uint8_t> colormaps;            // COLORMAP: 34 maps x 256 entries
  Picture wall;                              // the room's wall texture (composited)
  Flat floor, ceiling;
  std::map<std::string, Picture> sprites;    // by lump name, e.g. "TREDA0"

  const Picture& sprite(const std::string& lump) const;  // throws if absent
  const uint8_t* colormap(int level) const { return colormaps.data() + 256 * level; }

  // Load everything `scenario` needs from the WAD at `wad_path`. Throws std::runtime_error naming
  // the file and what is missing or malformed.
  static std::shared_ptr<const Assets> load(const std::string& wad_path,
                                            const sim::Scenario& scenario);
};

// The lump of one animation frame of a class: sprite name + frame letter + '0' (rotation 0), e.g.
// "TREDA0".
std::string sprite_lump(const sim::ObjectClass& cls, const sim::SpriteFrame& frame);

// The Freedoom IWAD path baked in at build time, overridable with LANGGROUND_WAD.
std::string default_wad_path();

}  // namespace langground::render
