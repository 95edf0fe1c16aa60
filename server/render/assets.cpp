#include "server/render/assets.h"

#include <cstdlib>
#include <stdexcept>

#include "server/render/wad.h"

namespace langground::render {

const Picture& Assets::sprite(const std::string& lump) const {
  const auto it = sprites.find(lump);
  if (it == sprites.end())
    throw std::runtime_error("assets from '" + wad_path + "': sprite '" + lump + "' was not loaded");
  return it->second;
}

std::string sprite_lump(const sim::ObjectClass& cls, const sim::SpriteFrame& frame) {
  return cls.sprite + frame.letter + '0';
}

std::shared_ptr<const Assets> Assets::load(const std::string& wad_path, const sim::Scenario& scenario) {
  const Wad wad = Wad::open(wad_path);
  auto a = std::make_shared<Assets>();
  a->wad_path = wad_path;
  a->palette = wad.palette(0);
  a->colormaps = wad.colormaps();
  a->wall = wad.texture(scenario.room.wall_texture);
  a->floor = wad.flat(scenario.room.floor_flat);
  a->ceiling = wad.flat(scenario.room.ceiling_flat);
  for (const sim::ObjectClass& c : scenario.classes) {
    if (c.sprite.size() != 4)
      throw std::runtime_error("assets from '" + wad_path + "': class '" + c.name + "' has sprite name '" +
                               c.sprite + "' (expected 4 characters)");
    if (c.frames.empty())
      throw std::runtime_error("assets from '" + wad_path + "': class '" + c.name + "' has no frames");
    for (const sim::SpriteFrame& f : c.frames) {
      const std::string lump = sprite_lump(c, f);
      if (!a->sprites.count(lump)) a->sprites.emplace(lump, wad.sprite(lump));
    }
  }
  return a;
}

std::string default_wad_path() {
  if (const char* env = std::getenv("LANGGROUND_WAD"); env && *env) return env;
  return LANGGROUND_WAD_PATH;
}

}  // namespace langground::render
