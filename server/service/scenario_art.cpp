#include "server/service/scenario_art.h"

#include <set>
#include <stdexcept>

namespace langground::service {

namespace {

// Art sets no env uses any more are dropped once the cache holds more than this many.
constexpr size_t kKeepUnused = 8;

}  // namespace

ScenarioArt::ScenarioArt(std::string wad_path)
    : wad_path_(std::move(wad_path)), wad_(render::Wad::open(wad_path_)) {}

std::vector<std::string> ScenarioArt::missing(const sim::Scenario& s) const {
  std::vector<std::string> out;
  const std::string in_wad = " is not in the WAD '" + wad_path_ + "'";
  try {
    (void)wad_.texture(s.room.wall_texture);
  } catch (const std::exception& e) {
    out.push_back("room.wall_texture = '" + s.room.wall_texture + "': no such wall texture (" +
                  e.what() + ")");
  }
  if (wad_.find_flat(s.room.floor_flat) < 0)
    out.push_back("room.floor_flat = '" + s.room.floor_flat + "': flat" + in_wad);
  if (wad_.find_flat(s.room.ceiling_flat) < 0)
    out.push_back("room.ceiling_flat = '" + s.room.ceiling_flat + "': flat" + in_wad);
  for (size_t i = 0; i < s.classes.size(); ++i) {
    const sim::ObjectClass& c = s.classes[i];
    const std::string field = "classes[" + std::to_string(i) + "] ('" + c.name + "').sprite = '" +
                              c.sprite + "'";
    std::string lumps;
    for (const sim::SpriteFrame& f : c.frames) {
      const std::string lump = render::sprite_lump(c, f);
      if (wad_.find_sprite(lump) < 0 && lumps.find(lump) == std::string::npos)
        lumps += (lumps.empty() ? "" : ", ") + lump;
    }
    if (!lumps.empty()) out.push_back(field + ": sprite frame(s) " + lumps + in_wad);
  }
  return out;
}

std::string ScenarioArt::key(const sim::Scenario& s) {
  std::string k = s.room.wall_texture + "|" + s.room.floor_flat + "|" + s.room.ceiling_flat;
  std::set<std::string> lumps;
  for (const sim::ObjectClass& c : s.classes)
    for (const sim::SpriteFrame& f : c.frames) lumps.insert(render::sprite_lump(c, f));
  for (const std::string& l : lumps) k += "|" + l;
  return k;
}

std::shared_ptr<const render::Assets> ScenarioArt::assets(const sim::Scenario& s) {
  const std::string k = key(s);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache_.find(k);
    if (it != cache_.end()) return it->second;
  }
  auto loaded = render::Assets::load(wad_path_, s);  // outside the lock: it reads the WAD
  std::lock_guard<std::mutex> lock(mu_);
  auto [it, fresh] = cache_.emplace(k, loaded);
  if (fresh && cache_.size() > kKeepUnused) {
    for (auto e = cache_.begin(); e != cache_.end();) {
      if (e != it && e->second.use_count() == 1) e = cache_.erase(e);
      else ++e;
    }
  }
  return it->second;
}

}  // namespace langground::service
