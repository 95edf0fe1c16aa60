// The WAD reader against the installed Freedoom IWAD (expected values read with an independent
// script) and against small hand-made WADs that are broken in specific ways.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "server/render/assets.h"
#include "server/render/wad.h"

namespace langground::render {
namespace {

using Bytes = std::vector<uint8_t>;

void put32(Bytes& b, size_t at, int32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(uint32_t(v) >> (8 * i));
}
void push16(Bytes& b, int16_t v) {
  b.push_back(uint8_t(v));
  b.push_back(uint8_t(uint16_t(v) >> 8));
}
void push32(Bytes& b, int32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(uint8_t(uint32_t(v) >> (8 * i)));
}

// A WAD with the given lumps, directory at the end.
Bytes make_wad(const std::vector<std::pair<std::string, Bytes>>& lumps, const char* magic = "PWAD") {
  Bytes b(magic, magic + 4);
  b.resize(12);
  std::vector<std::pair<int32_t, int32_t>> where;
  for (const auto& [name, data] : lumps) {
    where.push_back({int32_t(b.size()), int32_t(data.size())});
    b.insert(b.end(), data.begin(), data.end());
  }
  put32(b, 4, int32_t(lumps.size()));
  put32(b, 8, int32_t(b.size()));
  for (size_t i = 0; i < lumps.size(); ++i) {
    push32(b, where[i].first);
    push32(b, where[i].second);
    std::string n = lumps[i].first;
    n.resize(8, '\0');
    b.insert(b.end(), n.begin(), n.end());
  }
  return b;
}

// A 2x3 patch: column 0 fully opaque (indices 1,2,3), column 1 has one texel at y = 1 (index 9).
Bytes make_patch() {
  Bytes p;
  push16(p, 2);
  push16(p, 3);
  push16(p, 1);   // left offset
  push16(p, -2);  // top offset
  push32(p, 16);
  push32(p, 22);
  // column 0 at 16: post top 0, length 3, pad, 1 2 3, pad, end
  for (uint8_t v : {0, 3, 0, 1, 2, 3, 0, 0xFF}) p.push_back(v);
  // column 1 at 24 (16 + 8)? keep the table honest: it starts at 24
  put32(p, 12, 24);
  for (uint8_t v : {1, 1, 0, 9, 0, 0xFF}) p.push_back(v);
  return p;
}

std::string expect_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return "";
}

std::string temp_file(const std::string& name, const Bytes& bytes) {
  const auto path = std::filesystem::temp_directory_path() / ("langground_wad_test_" + name);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  return path.string();
}

// The error of Wad::open on `bytes` written to a temporary file; it must name the file.
std::string open_error(const std::string& name, const Bytes& bytes) {
  const std::string path = temp_file(name, bytes);
  const std::string msg = expect_error([&] { Wad::open(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  std::filesystem::remove(path);
  return msg;
}

const Wad& freedoom() {
  static const Wad w = Wad::open(default_wad_path());
  return w;
}

TEST(Wad, FreedoomDirectoryAndLookups) {
  const Wad& w = freedoom();
  EXPECT_TRUE(w.is_iwad());
  EXPECT_EQ(w.lumps().size(), 3649u);
  EXPECT_GE(w.find("PLAYPAL"), 0);
  EXPECT_EQ(w.find("playpal"), w.find("PLAYPAL"));  // names are case-insensitive
  EXPECT_EQ(w.find("NO_SUCH"), -1);
  EXPECT_GE(w.find_sprite("TREDA0"), 0);
  EXPECT_EQ(w.find_sprite("FLAT1"), -1);  // flats are outside the sprite namespace
  EXPECT_GE(w.find_flat("FLAT1"), 0);
  EXPECT_EQ(w.find_flat("TREDA0"), -1);
}

TEST(Wad, PaletteColormapAndFlats) {
  const Wad& w = freedoom();
  const auto pal = w.palette(0);
  EXPECT_EQ(pal[0], (Rgb{0, 0, 0}));
  EXPECT_EQ(pal[1], (Rgb{31, 23, 11}));
  EXPECT_EQ(pal[2], (Rgb{23, 15, 7}));
  EXPECT_THROW(w.palette(14), std::runtime_error);  // PLAYPAL holds 14 palettes (0..13)
  const auto cm = w.colormaps();
  ASSERT_EQ(cm.size(), 34u * 256u);
  for (int i = 0; i < 256; i += 37) EXPECT_EQ(cm[i], i) << "colormap 0 is the identity for most entries";
  const Flat floor = w.flat("FLAT1"), ceiling = w.flat("CEIL4_1");
  EXPECT_EQ((std::vector<int>{floor.index[0], floor.index[1], floor.index[2], floor.index[3]}),
            (std::vector<int>{3, 107, 105, 107}));
  EXPECT_EQ((std::vector<int>{ceiling.index[0], ceiling.index[1], ceiling.index[2], ceiling.index[3]}),
            (std::vector<int>{246, 245, 246, 246}));
}

TEST(Wad, CompositeTextureGstone1) {
  const Picture t = freedoom().texture("GSTONE1");
  EXPECT_EQ(t.width, 256);
  EXPECT_EQ(t.height, 128);
  // Four 64x128 patches side by side cover it completely.
  for (uint8_t o : t.opaque) ASSERT_EQ(o, 1);
  // Column 64 is WALL48_2's first column.
  const Picture p2 = freedoom().patch(freedoom().find("WALL48_2"));
  for (int y = 0; y < 128; ++y) ASSERT_EQ(t.index[64 * 128 + y], p2.index[y]);
}

struct SpriteFacts {
  const char* name;
  int width, height, left, top;
};

TEST(Wad, SpriteSizesAndOffsets) {
  // Read from the lump headers with an independent script.
  const SpriteFacts facts[] = {
      {"TREDA0", 26, 94, 14, 94}, {"TBLUA0", 26, 94, 13, 94}, {"TBLUB0", 26, 96, 13, 96},
      {"COL4A0", 38, 43, 18, 40}, {"ARM1A0", 31, 17, 15, 17}, {"COL1A0", 35, 56, 18, 53},
      {"RKEYA0", 15, 21, 8, 19},  {"SMBTA0", 18, 67, 9, 67},  {"BSKUA0", 13, 16, 6, 17},
  };
  for (const auto& f : facts) {
    const Picture p = freedoom().sprite(f.name);
    EXPECT_EQ(p.width, f.width) << f.name;
    EXPECT_EQ(p.height, f.height) << f.name;
    EXPECT_EQ(p.left_offset, f.left) << f.name;
    EXPECT_EQ(p.top_offset, f.top) << f.name;
    ASSERT_EQ(p.index.size(), size_t(p.width) * p.height);
    int opaque = 0;
    for (uint8_t o : p.opaque) opaque += o;
    EXPECT_GT(opaque, p.width * p.height / 5) << f.name << " should be mostly covered";
    EXPECT_LT(opaque, p.width * p.height) << f.name << " has transparent texels";
  }
}

TEST(Wad, DecodesPatchPosts) {
  const Wad w = Wad::from_bytes(make_wad({{"S_START", {}}, {"TESTA0", make_patch()}, {"S_END", {}}}), "mem");
  const Picture p = w.sprite("TESTA0");
  EXPECT_EQ(p.width, 2);
  EXPECT_EQ(p.height, 3);
  EXPECT_EQ(p.left_offset, 1);
  EXPECT_EQ(p.top_offset, -2);
  EXPECT_EQ(p.index, (std::vector<uint8_t>{1, 2, 3, 0, 9, 0}));
  EXPECT_EQ(p.opaque, (std::vector<uint8_t>{1, 1, 1, 0, 1, 0}));
}

TEST(Wad, MissingFileNamesIt) {
  const std::string msg = expect_error([] { Wad::open("/nonexistent/dir/x.wad"); });
  EXPECT_NE(msg.find("/nonexistent/dir/x.wad"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST(Wad, BadMagic) {
  Bytes b = make_wad({{"A", {1, 2}}});
  b[0] = 'X';
  const std::string msg = open_error("bad_magic.wad", b);
  EXPECT_NE(msg.find("bad magic 'XWAD'"), std::string::npos) << msg;
}

TEST(Wad, TooShortAndTruncatedDirectory) {
  EXPECT_NE(expect_error([] { Wad::from_bytes(Bytes{'I', 'W', 'A', 'D'}, "short.wad"); }).find("too short"),
            std::string::npos);
  Bytes b = make_wad({{"A", {1, 2}}, {"B", {3}}});
  b.resize(b.size() - 5);  // cut into the last directory entry
  const std::string msg = open_error("truncated.wad", b);
  EXPECT_NE(msg.find("truncated directory"), std::string::npos) << msg;
}

TEST(Wad, LumpOutOfRange) {
  Bytes b = make_wad({{"A", {1, 2}}, {"BIGLUMP", {3}}});
  const size_t dir = size_t(b[8]) | size_t(b[9]) << 8;
  put32(b, dir + 16 + 4, 100000);  // second lump's size
  const std::string msg = expect_error([&] { Wad::from_bytes(b, "range.wad"); });
  EXPECT_NE(msg.find("range.wad"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'BIGLUMP' out of range"), std::string::npos) << msg;
}

TEST(Wad, MalformedPatches) {
  auto load = [](Bytes patch) {
    const Wad w = Wad::from_bytes(make_wad({{"S_START", {}}, {"BADPA0", std::move(patch)}, {"S_END", {}}}), "bad.wad");
    w.sprite("BADPA0");
  };
  Bytes p = make_patch();
  put32(p, 12, 5000);  // column offset past the end
  std::string msg = expect_error([&] { load(p); });
  EXPECT_NE(msg.find("malformed patch 'BADPA0'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.wad"), std::string::npos) << msg;

  p = make_patch();
  p.resize(p.size() - 3);  // last post's data cut off
  EXPECT_NE(expect_error([&] { load(p); }).find("malformed patch"), std::string::npos);

  p = make_patch();
  p[0] = 0;  // width 0
  p[1] = 0;
  EXPECT_NE(expect_error([&] { load(p); }).find("bad size"), std::string::npos);

  EXPECT_NE(expect_error([&] { load(Bytes{1, 0}); }).find("only 2 bytes"), std::string::npos);
}

TEST(Wad, MissingLumpsAreNamed) {
  const Wad w = Wad::from_bytes(make_wad({{"S_START", {}}, {"S_END", {}}}), "empty.wad");
  EXPECT_NE(expect_error([&] { w.sprite("TREDA0"); }).find("sprite 'TREDA0'"), std::string::npos);
  EXPECT_NE(expect_error([&] { w.flat("FLAT1"); }).find("flat 'FLAT1'"), std::string::npos);
  EXPECT_NE(expect_error([&] { w.palette(); }).find("PLAYPAL"), std::string::npos);
  EXPECT_NE(expect_error([&] { w.texture("GSTONE1"); }).find("PNAMES"), std::string::npos);
  EXPECT_NE(expect_error([&] { freedoom().texture("NOSUCHTX"); }).find("missing texture 'NOSUCHTX'"),
            std::string::npos);
}

}  // namespace
}  // namespace langground::render
