// The headless EGL context: creation, an offscreen framebuffer read back exactly, shader errors
// that name the program, and the one-thread-at-a-time rule. Skipped (with the reason) where EGL
// cannot start at all.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "server/render/egl_context.h"
#include "server/render/egl_gl.h"

namespace langground::render {
namespace {

// A context, or a skip with EGL's reason if this machine has no usable EGL.
std::unique_ptr<EglContext> make_context_or_null(std::string* why) {
  try {
    return std::make_unique<EglContext>();
  } catch (const std::runtime_error& e) {
    *why = e.what();
    return nullptr;
  }
}

#define REQUIRE_EGL(ctx)                                          \
  std::string egl_reason;                                         \
  auto ctx = make_context_or_null(&egl_reason);                   \
  if (!ctx) GTEST_SKIP() << "EGL cannot start here: " << egl_reason

TEST(EglContext, CreatesDesktopGl33CoreContext) {
  REQUIRE_EGL(ctx);
  ASSERT_TRUE(ctx->is_current());
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 33) << ctx->description();
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT) << ctx->description();
  EXPECT_NE(ctx->description().find("GL_RENDERER"), std::string::npos);
  std::printf("EGL context: %s\n", ctx->description().c_str());
}

TEST(EglContext, ClearsAnOffscreenFramebufferAndReadsItBackExactly) {
  REQUIRE_EGL(ctx);
  GLuint rb = 0, fbo = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 8, 4);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
  ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  glViewport(0, 0, 8, 4);
  // k/255 values must come back as exactly k (the renderer's palette colours rely on it).
  glClearColor(17 / 255.f, 200 / 255.f, 3 / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  std::array<uint8_t, 8 * 4 * 3> rgb{};
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, 8, 4, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
  gl_check("clear and read back");
  for (size_t i = 0; i < rgb.size(); i += 3) {
    ASSERT_EQ(rgb[i], 17);
    ASSERT_EQ(rgb[i + 1], 200);
    ASSERT_EQ(rgb[i + 2], 3);
  }
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &rb);
}

TEST(EglContext, ShaderErrorsNameTheProgramAndCarryTheLog) {
  REQUIRE_EGL(ctx);
  const char* vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
  const char* bad_fs = "#version 330 core\nout vec4 c;\nvoid main() { c = undefined_name; }\n";
  try {
    gl_link_program("broken-test-program", vs, bad_fs);
    FAIL() << "a fragment shader with an undefined name compiled";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken-test-program"), std::string::npos) << what;
    EXPECT_NE(what.find("fragment"), std::string::npos) << what;
    EXPECT_NE(what.find("undefined_name"), std::string::npos) << what;
  }
  const char* good_fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
  const GLuint program = gl_link_program("good", vs, good_fs);
  EXPECT_NE(program, 0u);
  EXPECT_THROW(gl_uniform(program, "good", "u_absent"), std::runtime_error);
  glDeleteProgram(program);
}

TEST(EglContext, GlErrorsAreReportedWithTheirNameAndCall) {
  REQUIRE_EGL(ctx);
  glBindTexture(GL_TEXTURE_2D, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_RGBA);  // an invalid enum value
  try {
    gl_check("setting a bad filter");
    FAIL() << "no GL error reported";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("setting a bad filter"), std::string::npos) << what;
    EXPECT_NE(what.find("GL_INVALID_ENUM"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(gl_check("nothing after the error was drained"));
}

TEST(EglContext, IsUsedByOneThreadAtATime) {
  REQUIRE_EGL(ctx);
  ASSERT_TRUE(ctx->is_current());
  // Current here: another thread cannot take it, and is told why.
  std::string error;
  std::thread([&] {
    try {
      ctx->make_current();
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
  }).join();
  EXPECT_NE(error.find("EGL_BAD_ACCESS"), std::string::npos) << "got: '" << error << "'";
  // Released here, it moves.
  ctx->release();
  EXPECT_FALSE(ctx->is_current());
  bool other_thread_ok = false;
  std::thread([&] {
    ctx->make_current();
    GLint major = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    other_thread_ok = major >= 3;
    ctx->release();
  }).join();
  EXPECT_TRUE(other_thread_ok);
  ctx->make_current();
  EXPECT_TRUE(ctx->is_current());
}

TEST(EglContext, SeveralContextsShareTheDisplay) {
  REQUIRE_EGL(first);
  EglContext second;  // a second context on the same (already initialised) display
  EXPECT_TRUE(second.is_current());
  EXPECT_FALSE(first->is_current());
  first->make_current();
  EXPECT_TRUE(first->is_current());
  EXPECT_EQ(first->description(), second.description());
}

TEST(EglErrors, NameCommonCodes) {
  EXPECT_EQ(egl_error_string(0x3002), "EGL_BAD_ACCESS (0x3002)");
  EXPECT_EQ(gl_error_string(0x0502), "GL_INVALID_OPERATION (0x0502)");
  EXPECT_NE(egl_error_string(0x1234).find("unknown"), std::string::npos);
}

}  // namespace
}  // namespace langground::render
