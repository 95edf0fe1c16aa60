// Assets::load for the benchmark scenario, lookups and the WAD path default.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

#include "server/render/assets.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

TEST(Assets, LoadsEverythingTheScenarioUses) {
  const auto a = testing::assets();
  EXPECT_EQ(a->wad_path, default_wad_path());
  EXPECT_EQ(a->wall.width, 256);
  EXPECT_EQ(a->wall.height, 128);
  EXPECT_EQ(a->colormaps.size(), 34u * 256u);
  size_t frames = 0;
  for (const auto& cls : testing::scenario()->classes)
    for (const auto& f : cls.frames) {
      const std::string lump = cls.sprite + f.letter + '0';
      EXPECT_NO_THROW(a->sprite(lump)) << lump;
      ++frames;
    }
  EXPECT_EQ(a->sprites.size(), frames);  // every frame lump is distinct
  EXPECT_EQ(a->sprite("TREDA0").height, 94);
  EXPECT_EQ(a->colormap(1), a->colormaps.data() + 256);
}

TEST(Assets, SpriteLumpIsNameFrameLetterAndRotationZero) {
  const sim::Scenario& sc = *testing::scenario();
  const int c = sc.find_class("BlueTorch");
  ASSERT_GE(c, 0);
  const sim::ObjectClass& torch = sc.classes[c];
  ASSERT_GE(torch.frames.size(), 2u);
  EXPECT_EQ(sprite_lump(torch, torch.frames[0]), "TBLUA0");
  EXPECT_EQ(sprite_lump(torch, torch.frames[1]), "TBLUB0");
}

TEST(Assets, UnknownSpriteIsAnError) {
  try {
    testing::assets()->sprite("NOPEA0");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("NOPEA0"), std::string::npos) << e.what();
  }
}

TEST(Assets, MissingSpriteInWadNamesClassAndLump) {
  sim::Scenario sc = *testing::scenario();
  sc.classes[0].sprite = "ZZZZ";
  try {
    Assets::load(default_wad_path(), sc);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ZZZZA0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(default_wad_path()), std::string::npos) << e.what();
  }
  sc.classes[0].sprite = "TOOLONG";
  EXPECT_THROW(Assets::load(default_wad_path(), sc), std::runtime_error);
}

TEST(Assets, MissingWadFile) {
  EXPECT_THROW(Assets::load("/nonexistent/freedoom2.wad", *testing::scenario()), std::runtime_error);
}

TEST(Assets, DefaultPathHonoursEnvironment) {
  const char* old = std::getenv("LANGGROUND_WAD");
  const std::string saved = old ? old : "";
  setenv("LANGGROUND_WAD", "/tmp/other.wad", 1);
  EXPECT_EQ(default_wad_path(), "/tmp/other.wad");
  unsetenv("LANGGROUND_WAD");
  EXPECT_EQ(default_wad_path(), LANGGROUND_TEST_BUILTIN_WAD);
  if (old) setenv("LANGGROUND_WAD", saved.c_str(), 1);
}

}  // namespace
}  // namespace langground::render
