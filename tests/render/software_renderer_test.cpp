// The software backend: factory, determinism, animation, occlusion, the projection of objects
// into the image and the absence of heap allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "server/render/camera.h"
#include "server/render/lighting.h"
#include "server/render/renderer.h"
#include "server/render/software_renderer.h"
#include "server/sim/env.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

using Image = std::vector<uint8_t>;

struct Frame {
  int w, h;
  Image rgb;
  const uint8_t* px(int x, int y) const { return rgb.data() + 3 * (size_t(y) * w + x); }
  bool same_px(const Frame& o, int x, int y) const {
    const uint8_t *a = px(x, y), *b = o.px(x, y);
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
  }
};

Frame render(const sim::EpisodeState& st, int w = 400, int h = 225) {
  SoftwareRenderer r(testing::assets(), testing::scenario(), w, h);
  Frame f{w, h, Image(size_t(w) * h * 3)};
  r.render(st, f.rgb.data());
  return f;
}

sim::EpisodeState without_objects(sim::EpisodeState st) {
  st.objects.clear();
  return st;
}

TEST(Backend, NamesRoundTrip) {
  EXPECT_EQ(parse_backend("software"), Backend::kSoftware);
  EXPECT_EQ(parse_backend("egl"), Backend::kEgl);
  EXPECT_STREQ(to_string(Backend::kSoftware), "software");
  EXPECT_STREQ(to_string(Backend::kEgl), "egl");
  try {
    parse_backend("vulkan");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'vulkan'"), std::string::npos) << e.what();
  }
}

TEST(Backend, FactoryChecksSizes) {
  for (auto [w, h] : {std::pair{7, 64}, {64, 7}, {4097, 64}, {64, 0}})
    EXPECT_THROW(make_renderer(Backend::kSoftware, testing::assets(), testing::scenario(), w, h),
                 std::invalid_argument)
        << w << "x" << h;
  EXPECT_THROW(make_renderer(Backend::kSoftware, nullptr, testing::scenario(), 64, 64), std::invalid_argument);
  auto r = make_renderer(Backend::kSoftware, testing::assets(), testing::scenario(), 8, 8);
  EXPECT_EQ(r->backend(), Backend::kSoftware);
  EXPECT_EQ(r->width(), 8);
  EXPECT_EQ(r->height(), 8);
}

#ifndef LANGGROUND_HAVE_EGL
TEST(Backend, EglUnavailableSaysSo) {
  try {
    make_renderer(Backend::kEgl, testing::assets(), testing::scenario(), 64, 64);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("built without EGL"), std::string::npos) << e.what();
  }
}
#endif

TEST(Animation, FramesCycleFromTicZero) {
  const sim::Scenario& sc = *testing::scenario();
  const sim::ObjectClass& torch = sc.classes[sc.find_class("RedTorch")];  // ABCD, 4 tics each
  ASSERT_EQ(torch.frames.size(), 4u);
  const int expect[] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 0};
  for (int t = 0; t < 17; ++t) EXPECT_EQ(animation_frame(torch, t), expect[t]) << "tic " << t;
  EXPECT_EQ(animation_frame(torch, 16 * 1000 + 13), 3);
  const sim::ObjectClass& column = sc.classes[sc.find_class("TallGreenColumn")];
  EXPECT_EQ(animation_frame(column, 12345), 0);
  sim::ObjectClass once;  // A for 3 tics, then B forever
  once.frames = {{'A', 3, false}, {'B', -1, false}};
  EXPECT_EQ(animation_frame(once, 2), 0);
  EXPECT_EQ(animation_frame(once, 3), 1);
  EXPECT_EQ(animation_frame(once, 1000), 1);
}

TEST(SoftwareRenderer, Deterministic) {
  sim::EpisodeState st = testing::reference_state();
  st.agent.x = 140.25;
  st.agent.angle = sim::degrees_to_bam(17.3);
  st.tic = 37;
  const Frame a = render(st, 300, 168), b = render(st, 300, 168);
  EXPECT_EQ(a.rgb, b.rgb);
  // And the same renderer again, after drawing something else in between.
  SoftwareRenderer r(testing::assets(), testing::scenario(), 300, 168);
  Image c(a.rgb.size()), other(a.rgb.size());
  r.render(st, c.data());
  r.render(testing::reference_state(), other.data());
  r.render(st, c.data());
  EXPECT_EQ(a.rgb, c);
  EXPECT_NE(a.rgb, other);
}

TEST(SoftwareRenderer, EmptyRoomIsLeftRightSymmetricInLayout) {
  // Facing east from the room's centre line, the floor and ceiling meet the walls at mirrored
  // rows: the wall's top row in column x equals the one in column W-1-x (within one pixel).
  const sim::EpisodeState st = without_objects(testing::reference_state());
  SoftwareRenderer r(testing::assets(), testing::scenario(), 400, 225);
  Image rgb(400 * 225 * 3);
  r.render(st, rgb.data());
  const auto& depth = r.column_depth();
  for (int x = 0; x < 200; ++x) EXPECT_NEAR(depth[x], depth[399 - x], 0.02 * depth[x] + 1.5) << x;
  EXPECT_NEAR(depth[200], 256.0, 1.0);  // the east wall is 256 ahead
}

TEST(SoftwareRenderer, ObjectsBehindTheCameraOrWallsAreHidden) {
  sim::EpisodeState st = testing::reference_state();
  const Frame empty = render(without_objects(st));
  st.agent.angle = sim::degrees_to_bam(180.0);  // facing west, away from the row
  const Frame west = render(st), west_empty = render(without_objects(st));
  EXPECT_EQ(west.rgb, west_empty.rgb);
  // A thing beyond the east wall is clipped by the wall's depth in every column.
  sim::EpisodeState outside = without_objects(testing::reference_state());
  outside.objects.push_back({testing::scenario()->find_class("TallRedColumn"), 450.0, 512.0});
  EXPECT_EQ(render(outside).rgb, empty.rgb);
}

TEST(SoftwareRenderer, NearSpritesCoverFarOnes) {
  const int near_cls = testing::scenario()->find_class("TallGreenColumn");
  const int far_cls = testing::scenario()->find_class("TallRedColumn");
  sim::EpisodeState st = without_objects(testing::reference_state());
  st.objects = {{far_cls, 300.0, 512.0}, {near_cls, 200.0, 512.0}};
  const Frame both = render(st);
  std::swap(st.objects[0], st.objects[1]);  // list order must not matter
  EXPECT_EQ(render(st).rgb, both.rgb);
  st.objects = {{near_cls, 200.0, 512.0}};
  const Frame near_only = render(st);
  for (int y = 60; y < 165; ++y) {
    // The column's centre is opaque; there the near column alone decides the pixel.
    if (!near_only.same_px(render(without_objects(st)), 200, y)) {
      EXPECT_TRUE(both.same_px(near_only, 200, y)) << y;
    }
  }
}

TEST(SoftwareRenderer, AnimationChangesOnlyTheAnimatedObject) {
  sim::EpisodeState st = testing::easy_state({"RedTorch"});  // slot 0: y = 384, right of centre
  const Frame a = render(st);
  st.tic = 4;  // frame B
  const Frame b = render(st);
  EXPECT_NE(a.rgb, b.rgb);
  const Camera cam = make_camera(st, *testing::scenario(), 400, 225);
  const double xc = cam.screen_x(cam.right_of(256, 384), cam.forward_of(256, 384));
  for (int y = 0; y < 225; ++y)
    for (int x = 0; x < 400; ++x)
      if (!a.same_px(b, x, y)) {
        ASSERT_LT(std::abs(x + 0.5 - xc), 0.5 * 26 * cam.fx / 128 + 2) << x << "," << y;
      }
}

// The colours a sprite frame can produce at a view depth (its texels through its colormap).
std::set<int> sprite_colours(const std::string& lump, bool bright, double depth) {
  const auto& a = *testing::assets();
  const Picture& p = a.sprite(lump);
  const uint8_t* cmap = a.colormap(colormap_index(210, bright ? SurfaceKind::kBrightSprite : SurfaceKind::kSprite, depth));
  std::set<int> out;
  for (size_t i = 0; i < p.index.size(); ++i)
    if (p.opaque[i]) {
      const Rgb& c = a.palette[cmap[p.index[i]]];
      out.insert(c[0] << 16 | c[1] << 8 | c[2]);
    }
  return out;
}

TEST(SoftwareRenderer, CorrectObjectAppearsWhereItProjects) {
  const auto scenario = testing::scenario();
  sim::EnvConfig cfg;
  cfg.difficulty = sim::Difficulty::kEasy;
  sim::Env env(scenario, cfg);
  for (uint64_t seed = 0; seed < 12; ++seed) {
    env.reset(seed);
    const sim::EpisodeState& st = env.state();
    const sim::PlacedObject& obj = st.objects[st.correct_slot];
    const sim::ObjectClass& cls = scenario->classes[obj.class_index];
    const sim::SpriteFrame& frame = cls.frames[animation_frame(cls, st.tic)];
    const std::string lump = cls.sprite + frame.letter + '0';
    const Picture& pic = testing::assets()->sprite(lump);

    const Frame full = render(st), empty = render(without_objects(st));
    const Camera cam = make_camera(st, *scenario, 400, 225);
    const double depth = cam.forward_of(obj.x, obj.y);
    const int x = int(std::floor(cam.screen_x(cam.right_of(obj.x, obj.y), depth)));
    ASSERT_GE(x, 0);
    ASSERT_LT(x, 400);
    // The object's column shows it: a run of changed pixels about as tall as the sprite column
    // there, every one of them a colour of this sprite.
    const std::set<int> colours = sprite_colours(lump, frame.bright, depth);
    int changed = 0, top = 225, bottom = -1;
    for (int y = 0; y < 225; ++y) {
      if (full.same_px(empty, x, y)) continue;
      ++changed;
      top = std::min(top, y);
      bottom = std::max(bottom, y);
      const uint8_t* p = full.px(x, y);
      EXPECT_TRUE(colours.count(p[0] << 16 | p[1] << 8 | p[2]))
          << "seed " << seed << ": pixel (" << x << "," << y << ") is not a colour of " << lump;
    }
    EXPECT_GT(changed, 0.5 * pic.height * cam.fy / depth) << "seed " << seed << " " << cls.name;
    // Its top is where the sprite's top (top_offset above the floor) projects.
    const double y_top = cam.screen_y(pic.top_offset, depth);
    EXPECT_GE(top, y_top - 1.5) << "seed " << seed << " " << cls.name;
    EXPECT_LT(top, y_top + 0.5 * pic.height * cam.fy / depth) << "seed " << seed << " " << cls.name;
    EXPECT_LE(bottom, cam.screen_y(pic.top_offset - pic.height, depth) + 1.0) << "seed " << seed;
  }
}

TEST(SoftwareRenderer, RenderersRunInParallelThreads) {
  // One renderer per thread over shared assets and scenario gives exactly the serial frames.
  constexpr int kThreads = 4, kFrames = 30;
  auto state_for = [](int t, int f) {
    sim::EpisodeState st = testing::reference_state();
    st.agent.angle = sim::degrees_to_bam(7.0 * t + 3.0 * f);
    st.tic = f;
    return st;
  };
  std::vector<std::vector<Image>> serial(kThreads), parallel(kThreads);
  for (int t = 0; t < kThreads; ++t) {
    SoftwareRenderer r(testing::assets(), testing::scenario(), 64, 64);
    for (int f = 0; f < kFrames; ++f) {
      serial[t].emplace_back(64 * 64 * 3);
      r.render(state_for(t, f), serial[t].back().data());
    }
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      SoftwareRenderer r(testing::assets(), testing::scenario(), 64, 64);
      for (int f = 0; f < kFrames; ++f) {
        parallel[t].emplace_back(64 * 64 * 3);
        r.render(state_for(t, f), parallel[t].back().data());
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(serial[t], parallel[t]) << "thread " << t;
}

TEST(SoftwareRenderer, AllSizesRender) {
  const sim::EpisodeState st = testing::reference_state();
  for (auto [w, h] : {std::pair{8, 8}, {64, 64}, {300, 168}, {77, 301}}) {
    const Frame f = render(st, w, h);
    // Ceiling at the top, floor at the bottom: the top-left pixel is the dark blue ceiling.
    EXPECT_LT(f.px(0, 0)[0], 10) << w << "x" << h;
    EXPECT_GT(f.px(0, 0)[2], f.px(0, 0)[0]) << w << "x" << h;
    const uint8_t* fl = f.px(w / 2, h - 1);
    EXPECT_EQ(fl[0], fl[1]);  // FLAT1 is grey
    EXPECT_EQ(fl[1], fl[2]);
  }
}

}  // namespace
}  // namespace langground::render
