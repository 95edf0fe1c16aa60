// The EGL backend's contract: sizes, errors, determinism, a fully written output buffer, the
// threading rule, and the camera placing the room where camera.h says.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "server/render/camera.h"
#include "server/render/egl_renderer.h"
#include "server/render/renderer.h"
#include "server/sim/kinematics.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

namespace rt = langground::render::testing;

TEST(EglRenderer, RejectsSizesOutsideTheRangeNamingThem) {
  for (auto [w, h] : {std::pair{kMinSize - 1, 64}, std::pair{64, kMaxSize + 1}, std::pair{0, 0}}) {
    try {
      make_egl_renderer(rt::assets(), rt::scenario(), w, h);
      FAIL() << w << "x" << h << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(w) + "x" + std::to_string(h)),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(make_egl_renderer(nullptr, rt::scenario(), 64, 64), std::invalid_argument);
  EXPECT_THROW(make_egl_renderer(rt::assets(), nullptr, 64, 64), std::invalid_argument);
}

TEST(EglRenderer, ComesFromTheFactoryAsTheEglBackend) {
  std::unique_ptr<Renderer> r;
  try {
    r = make_renderer(Backend::kEgl, rt::assets(), rt::scenario(), 96, 54);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "EGL cannot start here: " << e.what();
  }
  EXPECT_EQ(r->backend(), Backend::kEgl);
  EXPECT_EQ(r->width(), 96);
  EXPECT_EQ(r->height(), 54);
}

TEST(EglRenderer, WritesEveryByteAndIsDeterministic) {
  REQUIRE_EGL_RENDERER(r, 123, 77);  // odd sizes: no row padding may leak into the output
  const sim::EpisodeState s = rt::reference_state();
  std::vector<uint8_t> zeros(123 * 77 * 3 + 16, 0x00), ones(zeros.size(), 0xFF);
  r->render(s, zeros.data());
  r->render(s, ones.data());
  EXPECT_TRUE(std::equal(zeros.begin(), zeros.begin() + 123 * 77 * 3, ones.begin()));
  // Nothing written past the end.
  for (size_t i = 123 * 77 * 3; i < zeros.size(); ++i) {
    EXPECT_EQ(zeros[i], 0x00);
    EXPECT_EQ(ones[i], 0xFF);
  }
}

TEST(EglRenderer, ImageChangesWithTheViewAndTheAnimation) {
  REQUIRE_EGL_RENDERER(r, 64, 64);
  std::vector<uint8_t> a(64 * 64 * 3), b(a.size());
  sim::EpisodeState s = rt::reference_state();
  r->render(s, a.data());
  sim::EpisodeState turned = s;
  turned.agent.angle = sim::degrees_to_bam(30);
  r->render(turned, b.data());
  EXPECT_NE(a, b);
  sim::EpisodeState later = s;
  later.tic = 4;  // the torches' second frame
  r->render(later, b.data());
  EXPECT_NE(a, b);
}

// The top-down orientation and the camera of camera.h: at the Easy reset the view looks east
// along the room's middle; the ceiling is above the horizon and the floor below, and the far
// wall's top and bottom edges sit at the rows camera.h predicts.
TEST(EglRenderer, PlacesTheFarWallWhereTheCameraModelSays) {
  const int w = 400, h = 225;
  REQUIRE_EGL_RENDERER(r, w, h);
  sim::EpisodeState s = rt::reference_state();
  s.objects.clear();
  std::vector<uint8_t> rgb(w * h * 3);
  r->render(s, rgb.data());
  const Camera cam = make_camera(s, *rt::scenario(), w, h);
  const sim::Room& room = rt::scenario()->room;
  const double depth = room.x1 - cam.x;
  const double y_top = cam.screen_y(room.ceiling_z, depth);
  const double y_bottom = cam.screen_y(room.floor_z, depth);
  // First wall row: the first pixel centre at or below the edge.
  const int top = int(std::ceil(y_top - 0.5)), bottom = int(std::ceil(y_bottom - 0.5));
  ASSERT_GT(top, 1);
  ASSERT_LT(bottom, h - 1);
  // Rows change surface exactly there, judged over the middle columns by colour statistics of
  // whole rows (textures vary within a surface). The benchmark's ceiling is dark blue and its wall
  // grey-green: the blue channel dominates above the edge only.
  auto blue_minus_green = [&](int y) {
    double sum = 0;
    for (int x = w / 2 - 40; x < w / 2 + 40; ++x)
      sum += double(rgb[3 * (y * w + x) + 2]) - rgb[3 * (y * w + x) + 1];
    return sum / 80;
  };
  EXPECT_GT(blue_minus_green(top - 1), 0) << "row " << top - 1 << " should be ceiling";
  EXPECT_LT(blue_minus_green(top), 0) << "row " << top << " should be wall";
  // Floor below the bottom edge: grey (equal channels), unlike the wall.
  auto greyness = [&](int y) {
    double sum = 0;
    for (int x = w / 2 - 40; x < w / 2 + 40; ++x) {
      const uint8_t* p = &rgb[3 * (y * w + x)];
      sum += std::abs(int(p[0]) - int(p[1])) + std::abs(int(p[1]) - int(p[2]));
    }
    return sum / 80;
  };
  EXPECT_LT(greyness(bottom), greyness(bottom - 1)) << "rows " << bottom - 1 << "/" << bottom;
}

TEST(EglRenderer, RejectsBadObjectsNamingThem) {
  REQUIRE_EGL_RENDERER(r, 32, 32);
  std::vector<uint8_t> rgb(32 * 32 * 3);
  sim::EpisodeState s = rt::reference_state();
  s.objects[2].class_index = 999;
  try {
    r->render(s, rgb.data());
    FAIL() << "class index 999 accepted";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("999"), std::string::npos) << e.what();
  }
  s = rt::reference_state();
  s.objects.resize(40, s.objects[0]);
  EXPECT_THROW(r->render(s, rgb.data()), std::invalid_argument);
  EXPECT_THROW(r->render(rt::reference_state(), nullptr), std::invalid_argument);
  // Still usable after the errors.
  EXPECT_NO_THROW(r->render(rt::reference_state(), rgb.data()));
}

TEST(EglRenderer, MayBeCreatedOnOneThreadAndUsedOnAnother) {
  REQUIRE_EGL_RENDERER(r, 64, 64);  // created here
  std::vector<uint8_t> here(64 * 64 * 3), there(here.size());
  std::string error;
  std::thread worker([&] {
    try {
      r->render(rt::reference_state(), there.data());
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  worker.join();
  EXPECT_EQ(error, "");
  // Bound to the worker thread now (which has exited, releasing nothing): a fresh renderer on this
  // thread renders the same image.
  REQUIRE_EGL_RENDERER(r2, 64, 64);
  r2->render(rt::reference_state(), here.data());
  EXPECT_EQ(here, there);
}

TEST(EglRenderer, RefusesASecondThreadWhileBoundToTheFirst) {
  REQUIRE_EGL_RENDERER(r, 32, 32);
  std::vector<uint8_t> rgb(32 * 32 * 3), other(rgb.size());
  r->render(rt::reference_state(), rgb.data());  // bound to this thread now
  std::string error;
  std::thread([&] {
    try {
      r->render(rt::reference_state(), other.data());
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  }).join();
  EXPECT_NE(error.find("EGL_BAD_ACCESS"), std::string::npos) << "got: '" << error << "'";
  EXPECT_NO_THROW(r->render(rt::reference_state(), rgb.data()));  // still fine here
}

TEST(EglRenderer, SeveralRenderersInterleaveOnOneThread) {
  REQUIRE_EGL_RENDERER(a, 64, 64);
  REQUIRE_EGL_RENDERER(b, 80, 45);
  std::vector<uint8_t> a1(64 * 64 * 3), a2(a1.size()), b1(80 * 45 * 3), b2(b1.size());
  a->render(rt::reference_state(), a1.data());
  b->render(rt::reference_state(), b1.data());
  a->render(rt::reference_state(), a2.data());
  b->render(rt::reference_state(), b2.data());
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(b1, b2);
}

}  // namespace
}  // namespace langground::render
