// A reader for Doom WAD files (IWAD/PWAD): the lump directory, lookups (including the S_START /
// S_END sprite and F_START / F_END flat namespaces), and decoders for the lumps the renderer needs:
// PLAYPAL, COLORMAP, flats, patches (picture format) and TEXTURE1/TEXTURE2 + PNAMES composite
// textures. Every problem is reported as std::runtime_error naming the file and what is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "server/render/assets.h"

namespace langground::render {

struct WadLump {
  std::string name;  // upper case, at most 8 characters
  uint32_t offset = 0, size = 0;
};

class Wad {
 public:
  // Reads and validates the whole file (header, directory, every lump's extent).
  static Wad open(const std::string& path);
  // Parses a WAD held in memory; `origin` names it in error messages.
  static Wad from_bytes(std::vector<uint8_t> bytes, const std::string& origin);

  const std::string& path() const { return path_; }
  bool is_iwad() const { return iwad_; }
  const std::vector<WadLump>& lumps() const { return lumps_; }

  // Index of the last lump called `name` (later lumps override earlier ones, as in Doom), or -1.
  int find(const std::string& name) const;
  // Like find(), restricted to lumps strictly between the markers `start` and `end` (the first
  // `start` and the next `end` after it; nested sub-markers such as F1_START are skipped).
  int find_between(const std::string& name, const std::string& start, const std::string& end) const;
  int find_sprite(const std::string& name) const { return find_between(name, "S_START", "S_END"); }
  int find_flat(const std::string& name) const { return find_between(name, "F_START", "F_END"); }

  const uint8_t* lump_data(int index) const;
  uint32_t lump_size(int index) const;

  std::array<Rgb, 256> palette(int which = 0) const;  // PLAYPAL palette `which`
  std::vector<uint8_t> colormaps() const;             // COLORMAP (34 x 256)
  Flat flat(const std::string& name) const;           // a 64x64 flat from F_START..F_END
  Picture patch(int lump_index) const;                // a lump in patch (picture) format
  Picture sprite(const std::string& name) const;      // a patch from S_START..S_END
  Picture texture(const std::string& name) const;     // a TEXTURE1/TEXTURE2 composite

 private:
  [[noreturn]] void fail(const std::string& what) const;
  int require(int index, const std::string& what) const;

  std::string path_;
  bool iwad_ = false;
  std::vector<uint8_t> bytes_;
  std::vector<WadLump> lumps_;
};

}  // namespace langground::render
