// The art behind the server's scenarios: checks that everything a scenario names (every class's
// sprite frames, the wall texture, the floor and ceiling flats) is in the WAD, and shares loaded
// Assets between envs: one instance per distinct set of art, so hundreds of envs on one scenario
// (or on versions that changed only non-art fields) hold one copy. Thread-safe.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/render/assets.h"
#include "server/render/wad.h"
#include "server/sim/scenario.h"

namespace langground::service {

class ScenarioArt {
 public:
  // Opens the WAD once (throws std::runtime_error naming the file if it cannot).
  explicit ScenarioArt(std::string wad_path);

  // Every piece of art `s` names that the WAD lacks, one entry per field, e.g.
  // "classes[18] ('ShortPinkTorch').sprite = 'ZZZZ': sprite frame(s) ZZZZA0 is not in the WAD ...".
  std::vector<std::string> missing(const sim::Scenario& s) const;

  // The art for `s`, loaded on first use. Throws std::runtime_error naming what is missing.
  std::shared_ptr<const render::Assets> assets(const sim::Scenario& s);

  const std::string& wad_path() const { return wad_path_; }

 private:
  static std::string key(const sim::Scenario& s);

  std::string wad_path_;
  render::Wad wad_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<const render::Assets>> cache_;
};

}  // namespace langground::service
