#include "server/render/wad.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <stdexcept>

namespace langground::render {
namespace {

int32_t read_i32(const uint8_t* p) {
  return static_cast<int32_t>(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 |
                              uint32_t(p[3]) << 24);
}
int16_t read_i16(const uint8_t* p) { return static_cast<int16_t>(uint16_t(p[0]) | uint16_t(p[1]) << 8); }

// A lump name: up to 8 bytes, NUL-padded, compared case-insensitively (stored upper case).
std::string read_name(const uint8_t* p) {
  std::string s;
  for (int i = 0; i < 8 && p[i] != 0; ++i) s += static_cast<char>(std::toupper(p[i]));
  return s;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

constexpr int kMaxPictureSide = 4096;

}  // namespace

void Wad::fail(const std::string& what) const {
  throw std::runtime_error("WAD '" + path_ + "': " + what);
}

Wad Wad::open(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("WAD '" + path + "': cannot open file");
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error("WAD '" + path + "': cannot determine the file size");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw std::runtime_error("WAD '" + path + "': read error");
  return from_bytes(std::move(bytes), path);
}

Wad Wad::from_bytes(std::vector<uint8_t> bytes, const std::string& origin) {
  Wad w;
  w.path_ = origin;
  w.bytes_ = std::move(bytes);
  const auto& b = w.bytes_;
  if (b.size() < 12) w.fail("file too short for a WAD header (" + std::to_string(b.size()) + " bytes)");
  const std::string magic(b.begin(), b.begin() + 4);
  if (magic != "IWAD" && magic != "PWAD") w.fail("bad magic '" + magic + "' (expected IWAD or PWAD)");
  w.iwad_ = magic == "IWAD";
  const int32_t count = read_i32(&b[4]);
  const int32_t dir = read_i32(&b[8]);
  if (count < 0) w.fail("negative lump count " + std::to_string(count));
  if (dir < 0 || uint64_t(dir) + uint64_t(count) * 16 > b.size())
    w.fail("truncated directory: " + std::to_string(count) + " entries at offset " +
           std::to_string(dir) + " exceed the file size " + std::to_string(b.size()));
  w.lumps_.reserve(count);
  for (int32_t i = 0; i < count; ++i) {
    const uint8_t* e = &b[dir + 16 * size_t(i)];
    WadLump l;
    const int32_t off = read_i32(e), size = read_i32(e + 4);
    l.name = read_name(e + 8);
    if (off < 0 || size < 0 || uint64_t(off) + uint64_t(size) > b.size())
      w.fail("lump " + std::to_string(i) + " '" + l.name + "' out of range (offset " +
             std::to_string(off) + ", size " + std::to_string(size) + ", file size " +
             std::to_string(b.size()) + ")");
    l.offset = uint32_t(off);
    l.size = uint32_t(size);
    w.lumps_.push_back(std::move(l));
  }
  return w;
}

int Wad::find(const std::string& name) const {
  const std::string n = upper(name);
  for (int i = int(lumps_.size()) - 1; i >= 0; --i)
    if (lumps_[i].name == n) return i;
  return -1;
}

int Wad::find_between(const std::string& name, const std::string& start, const std::string& end) const {
  const std::string n = upper(name);
  int found = -1;
  bool inside = false;
  for (int i = 0; i < int(lumps_.size()); ++i) {
    const std::string& ln = lumps_[i].name;
    // Doom accepts the doubled forms (SS_START, FF_END) of the markers too.
    if (ln == start || ln == start.substr(0, 1) + start) {
      inside = true;
    } else if (ln == end || ln == end.substr(0, 1) + end) {
      inside = false;
    } else if (inside && ln == n) {
      found = i;
    }
  }
  return found;
}

int Wad::require(int index, const std::string& what) const {
  if (index < 0) fail("missing lump " + what);
  return index;
}

const uint8_t* Wad::lump_data(int index) const {
  if (index < 0 || index >= int(lumps_.size())) fail("no lump with index " + std::to_string(index));
  return bytes_.data() + lumps_[index].offset;
}

uint32_t Wad::lump_size(int index) const {
  if (index < 0 || index >= int(lumps_.size())) fail("no lump with index " + std::to_string(index));
  return lumps_[index].size;
}

std::array<Rgb, 256> Wad::palette(int which) const {
  const int i = require(find("PLAYPAL"), "PLAYPAL");
  if (which < 0 || uint64_t(which + 1) * 768 > lump_size(i))
    fail("PLAYPAL has " + std::to_string(lump_size(i) / 768) + " palettes; palette " +
         std::to_string(which) + " requested");
  std::array<Rgb, 256> pal{};
  const uint8_t* p = lump_data(i) + 768 * which;
  for (int c = 0; c < 256; ++c) pal[c] = {p[3 * c], p[3 * c + 1], p[3 * c + 2]};
  return pal;
}

std::vector<uint8_t> Wad::colormaps() const {
  const int i = require(find("COLORMAP"), "COLORMAP");
  if (lump_size(i) < 34 * 256)
    fail("COLORMAP is " + std::to_string(lump_size(i)) + " bytes, expected at least 8704 (34 maps)");
  const uint8_t* p = lump_data(i);
  return std::vector<uint8_t>(p, p + 34 * 256);
}

Flat Wad::flat(const std::string& name) const {
  const int i = require(find_flat(name), "flat '" + name + "' (between F_START and F_END)");
  if (lump_size(i) < 64 * 64)
    fail("flat '" + name + "' is " + std::to_string(lump_size(i)) + " bytes, expected 4096");
  Flat f;
  std::copy(lump_data(i), lump_data(i) + 64 * 64, f.index.begin());
  return f;
}

Picture Wad::patch(int lump_index) const {
  const uint8_t* p = lump_data(lump_index);
  const uint32_t size = lump_size(lump_index);
  const std::string& name = lumps_[lump_index].name;
  auto bad = [&](const std::string& what) { fail("malformed patch '" + name + "': " + what); };
  if (size < 8) bad("only " + std::to_string(size) + " bytes");
  Picture pic;
  pic.width = read_i16(p);
  pic.height = read_i16(p + 2);
  pic.left_offset = read_i16(p + 4);
  pic.top_offset = read_i16(p + 6);
  if (pic.width <= 0 || pic.height <= 0 || pic.width > kMaxPictureSide || pic.height > kMaxPictureSide)
    bad("bad size " + std::to_string(pic.width) + "x" + std::to_string(pic.height));
  if (8 + 4 * uint64_t(pic.width) > size) bad("column table runs past the lump end");
  pic.index.assign(size_t(pic.width) * pic.height, 0);
  pic.opaque.assign(size_t(pic.width) * pic.height, 0);
  for (int x = 0; x < pic.width; ++x) {
    const int32_t col = read_i32(p + 8 + 4 * x);
    if (col < 0 || uint32_t(col) >= size) bad("column " + std::to_string(x) + " offset out of range");
    uint32_t at = uint32_t(col);
    int top = -1;
    for (int posts = 0;; ++posts) {
      if (at >= size) bad("column " + std::to_string(x) + " runs past the lump end");
      const int delta = p[at];
      if (delta == 0xFF) break;
      if (posts > 1024) bad("column " + std::to_string(x) + " has too many posts");
      if (at + 2 >= size) bad("post header of column " + std::to_string(x) + " truncated");
      // Tall patches: a delta not above the previous post's is relative to it.
      top = delta <= top ? top + delta : delta;
      const int len = p[at + 1];
      if (uint64_t(at) + 3 + len + 1 > size)
        bad("post of column " + std::to_string(x) + " runs past the lump end");
      const uint8_t* src = p + at + 3;
      for (int k = 0; k < len; ++k) {
        const int y = top + k;
        if (y >= 0 && y < pic.height) {
          pic.index[size_t(x) * pic.height + y] = src[k];
          pic.opaque[size_t(x) * pic.height + y] = 1;
        }
      }
      at += 4 + len;
    }
  }
  return pic;
}

Picture Wad::sprite(const std::string& name) const {
  return patch(require(find_sprite(name), "sprite '" + name + "' (between S_START and S_END)"));
}

Picture Wad::texture(const std::string& name) const {
  const std::string n = upper(name);
  const int pn = require(find("PNAMES"), "PNAMES");
  const uint8_t* pnames = lump_data(pn);
  const uint32_t pn_size = lump_size(pn);
  if (pn_size < 4) fail("PNAMES truncated");
  const int32_t num_pnames = read_i32(pnames);
  if (num_pnames < 0 || 4 + 8 * uint64_t(num_pnames) > pn_size)
    fail("PNAMES declares " + std::to_string(num_pnames) + " names but is " + std::to_string(pn_size) +
         " bytes");

  for (const char* table : {"TEXTURE1", "TEXTURE2"}) {
    const int ti = find(table);
    if (ti < 0) continue;
    const uint8_t* t = lump_data(ti);
    const uint32_t ts = lump_size(ti);
    if (ts < 4) fail(std::string(table) + " truncated");
    const int32_t count = read_i32(t);
    if (count < 0 || 4 + 4 * uint64_t(count) > ts) fail(std::string(table) + " offset table truncated");
    for (int32_t k = 0; k < count; ++k) {
      const int32_t off = read_i32(t + 4 + 4 * k);
      if (off < 0 || uint64_t(off) + 22 > ts) fail(std::string(table) + " entry " + std::to_string(k) + " out of range");
      const uint8_t* e = t + off;
      if (read_name(e) != n) continue;
      Picture pic;
      pic.width = read_i16(e + 12);
      pic.height = read_i16(e + 14);
      const int npatches = read_i16(e + 20);
      if (pic.width <= 0 || pic.height <= 0 || pic.width > kMaxPictureSide || pic.height > kMaxPictureSide)
        fail("texture '" + n + "' has bad size " + std::to_string(pic.width) + "x" + std::to_string(pic.height));
      if (npatches < 0 || uint64_t(off) + 22 + 10 * uint64_t(npatches) > ts)
        fail("texture '" + n + "' patch list runs past the end of " + table);
      pic.index.assign(size_t(pic.width) * pic.height, 0);
      pic.opaque.assign(size_t(pic.width) * pic.height, 0);
      for (int m = 0; m < npatches; ++m) {
        const uint8_t* mp = e + 22 + 10 * m;
        const int ox = read_i16(mp), oy = read_i16(mp + 2), pidx = read_i16(mp + 4);
        if (pidx < 0 || pidx >= num_pnames)
          fail("texture '" + n + "' uses patch number " + std::to_string(pidx) + " outside PNAMES (" +
               std::to_string(num_pnames) + ")");
        const std::string pname = read_name(pnames + 4 + 8 * pidx);
        const Picture src = patch(require(find(pname), "patch '" + pname + "' of texture '" + n + "'"));
        // Composite with proper clipping on every side.
        for (int x = 0; x < src.width; ++x) {
          const int tx = ox + x;
          if (tx < 0 || tx >= pic.width) continue;
          for (int y = 0; y < src.height; ++y) {
            const int ty = oy + y;
            if (ty < 0 || ty >= pic.height || !src.opaque[size_t(x) * src.height + y]) continue;
            pic.index[size_t(tx) * pic.height + ty] = src.index[size_t(x) * src.height + y];
            pic.opaque[size_t(tx) * pic.height + ty] = 1;
          }
        }
      }
      return pic;
    }
  }
  fail("missing texture '" + n + "' (not in TEXTURE1/TEXTURE2)");
}

}  // namespace langground::render
