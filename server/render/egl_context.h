// A headless OpenGL 3.3 core context on EGL, with no window system: a GPU's EGL device where one
// exists (e.g. NVIDIA), else Mesa's surfaceless platform (llvmpipe on CPU-only machines), else any
// other EGL device. Rendering goes to framebuffer objects the user creates.
//
// All contexts in a process share one EGLDisplay (initialised once, terminated with the last
// context). A context may be used by one thread at a time; `make_current()` binds it to the calling
// thread and `release()` unbinds it so that another thread can take it.
#pragma once

#include <memory>
#include <string>

namespace langground::render {

class EglDisplay;  // process-wide, defined in egl_context.cpp

class EglContext {
 public:
  // Throws std::runtime_error naming the failed EGL call and its error code.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Make this context current on the calling thread (cheap when it already is). Throws
  // std::runtime_error if EGL refuses, e.g. because another thread still holds it.
  void make_current();
  // Unbind it from the calling thread if it is current there.
  void release();
  bool is_current() const;

  // Which EGL platform/device and GL renderer this context runs on, for logs and reports.
  const std::string& description() const { return description_; }

 private:
  std::shared_ptr<EglDisplay> display_;
  void* context_ = nullptr;  // EGLContext
  std::string description_;
};

// The EGL error name for a code from eglGetError(), e.g. "EGL_BAD_ACCESS (0x3002)".
std::string egl_error_string(int code);

}  // namespace langground::render
