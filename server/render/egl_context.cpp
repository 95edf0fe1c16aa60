#include "server/render/egl_context.h"

// Keep X11 out: the native types are never used (no window system here).
#define EGL_NO_X11 1
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "server/render/egl_gl.h"

namespace langground::render {

std::string egl_error_string(int code) {
  const char* name = "unknown EGL error";
  switch (code) {
    case EGL_SUCCESS: name = "EGL_SUCCESS"; break;
    case EGL_NOT_INITIALIZED: name = "EGL_NOT_INITIALIZED"; break;
    case EGL_BAD_ACCESS: name = "EGL_BAD_ACCESS"; break;
    case EGL_BAD_ALLOC: name = "EGL_BAD_ALLOC"; break;
    case EGL_BAD_ATTRIBUTE: name = "EGL_BAD_ATTRIBUTE"; break;
    case EGL_BAD_CONFIG: name = "EGL_BAD_CONFIG"; break;
    case EGL_BAD_CONTEXT: name = "EGL_BAD_CONTEXT"; break;
    case EGL_BAD_CURRENT_SURFACE: name = "EGL_BAD_CURRENT_SURFACE"; break;
    case EGL_BAD_DISPLAY: name = "EGL_BAD_DISPLAY"; break;
    case EGL_BAD_MATCH: name = "EGL_BAD_MATCH"; break;
    case EGL_BAD_NATIVE_PIXMAP: name = "EGL_BAD_NATIVE_PIXMAP"; break;
    case EGL_BAD_NATIVE_WINDOW: name = "EGL_BAD_NATIVE_WINDOW"; break;
    case EGL_BAD_PARAMETER: name = "EGL_BAD_PARAMETER"; break;
    case EGL_BAD_SURFACE: name = "EGL_BAD_SURFACE"; break;
    case EGL_CONTEXT_LOST: name = "EGL_CONTEXT_LOST"; break;
    default: break;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s (0x%04X)", name, static_cast<unsigned>(code));
  return buf;
}

namespace {

[[noreturn]] void throw_egl(const std::string& call) {
  throw std::runtime_error("EGL: " + call + " failed: " + egl_error_string(eglGetError()));
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == ' ' || p[n] == '\0';
    if (starts && ends) return true;
  }
  return false;
}

template <typename Fn>
Fn egl_proc(const char* name) {
  return reinterpret_cast<Fn>(eglGetProcAddress(name));
}

}  // namespace

// The process-wide display: found and initialised by the first context, terminated by the last.
class EglDisplay {
 public:
  static std::shared_ptr<EglDisplay> acquire() {
    static std::mutex mutex;
    static std::weak_ptr<EglDisplay> shared;
    std::lock_guard<std::mutex> lock(mutex);
    if (auto existing = shared.lock()) return existing;
    auto created = std::shared_ptr<EglDisplay>(new EglDisplay());
    shared = created;
    return created;
  }
  ~EglDisplay() {
    if (display_ != EGL_NO_DISPLAY) eglTerminate(display_);
  }

  EGLDisplay handle() const { return display_; }
  EGLConfig config() const { return config_; }
  const std::string& description() const { return description_; }

 private:
  struct Candidate {
    EGLenum platform;
    void* native;
    std::string name;
  };

  EglDisplay() {
    // llvmpipe reads LP_NUM_THREADS when the display is initialised: rasterising in the calling
    // thread is fastest at the small frame sizes used here and lets separate processes scale
    // (see docs of make_egl_renderer). A value the user set is respected.
    setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);

    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (client == nullptr) throw_egl("eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)");
    auto get_display = egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    const std::string client_list = *client ? client : "(none: no EGL vendor library loaded?)";
    if (get_display == nullptr || !has_extension(client, "EGL_EXT_platform_base")) {
      throw std::runtime_error(
          "EGL: eglGetPlatformDisplayEXT is unavailable (no EGL_EXT_platform_base); client "
          "extensions: " + client_list);
    }

    // Order: hardware devices, then Mesa surfaceless, then software devices.
    std::vector<Candidate> hardware, software;
    if (has_extension(client, "EGL_EXT_platform_device") &&
        has_extension(client, "EGL_EXT_device_enumeration")) {
      auto query_devices = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
      auto query_string = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
      EGLDeviceEXT devices[16];
      EGLint count = 0;
      if (query_devices != nullptr && query_devices(16, devices, &count) == EGL_TRUE) {
        for (EGLint i = 0; i < count; ++i) {
          const char* ext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
          const bool is_software = has_extension(ext, "EGL_MESA_device_software");
          Candidate c{EGL_PLATFORM_DEVICE_EXT, devices[i],
                      "EGL device " + std::to_string(i) + (is_software ? " (software)" : "")};
          (is_software ? software : hardware).push_back(c);
        }
      }
    }
    std::vector<Candidate> order = hardware;
    if (has_extension(client, "EGL_MESA_platform_surfaceless")) {
      order.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "Mesa surfaceless"});
    }
    order.insert(order.end(), software.begin(), software.end());
    if (order.empty()) {
      throw std::runtime_error(
          "EGL: no headless platform (neither EGL_EXT_platform_device with devices nor "
          "EGL_MESA_platform_surfaceless); client extensions: " + client_list);
    }

    std::string failures;
    for (const Candidate& c : order) {
      std::string why;
      if (try_candidate(get_display, c, &why)) return;
      failures += "\n  " + c.name + ": " + why;
    }
    throw std::runtime_error("EGL: no usable display for desktop OpenGL 3.3 core:" + failures);
  }

  bool try_candidate(PFNEGLGETPLATFORMDISPLAYEXTPROC get_display, const Candidate& c,
                     std::string* why) {
    EGLDisplay dpy = get_display(c.platform, c.native, nullptr);
    if (dpy == EGL_NO_DISPLAY) {
      *why = "eglGetPlatformDisplayEXT failed: " + egl_error_string(eglGetError());
      return false;
    }
    EGLint major = 0, minor = 0;
    if (eglInitialize(dpy, &major, &minor) != EGL_TRUE) {
      *why = "eglInitialize failed: " + egl_error_string(eglGetError());
      return false;
    }
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    const char* apis = eglQueryString(dpy, EGL_CLIENT_APIS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context")) {
      *why = "lacks EGL_KHR_surfaceless_context";
    } else if (!has_extension(apis, "OpenGL")) {
      *why = std::string("no desktop OpenGL API (EGL_CLIENT_APIS = ") + (apis ? apis : "?") + ")";
    } else {
      const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                EGL_OPENGL_BIT,   EGL_NONE};
      EGLint n = 0;
      if (eglChooseConfig(dpy, attribs, &config_, 1, &n) == EGL_TRUE && n > 0) {
        // a config compatible with pbuffers: accepted by every driver
      } else if (has_extension(ext, "EGL_KHR_no_config_context")) {
        config_ = EGL_NO_CONFIG_KHR;
      } else {
        *why = "no EGL config with EGL_OPENGL_BIT";
      }
      if (why->empty()) {
        display_ = dpy;
        const char* vendor = eglQueryString(dpy, EGL_VENDOR);
        description_ = c.name + ", EGL " + std::to_string(major) + "." + std::to_string(minor) +
                       " (" + (vendor ? vendor : "?") + ")";
        return true;
      }
    }
    eglTerminate(dpy);
    return false;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLConfig config_ = nullptr;
  std::string description_;
};

EglContext::EglContext() : display_(EglDisplay::acquire()) {
  // The API binding is per thread: set it on every thread that creates or binds a context.
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) throw_egl("eglBindAPI(EGL_OPENGL_API)");
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            3,
                            EGL_CONTEXT_MINOR_VERSION,
                            3,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
  EGLContext ctx =
      eglCreateContext(display_->handle(), display_->config(), EGL_NO_CONTEXT, attribs);
  if (ctx == EGL_NO_CONTEXT) {
    throw_egl("eglCreateContext(OpenGL 3.3 core) on " + display_->description());
  }
  context_ = ctx;
  make_current();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  description_ = display_->description() + "; GL_RENDERER " + (renderer ? renderer : "?") +
                 "; GL_VERSION " + (version ? version : "?");
}

EglContext::~EglContext() {
  // Current on this thread: unbind first so the context is destroyed now, not at thread exit.
  if (is_current()) {
    eglMakeCurrent(display_->handle(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_->handle(), static_cast<EGLContext>(context_));
}

bool EglContext::is_current() const { return eglGetCurrentContext() == context_; }

void EglContext::make_current() {
  if (is_current()) return;
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) throw_egl("eglBindAPI(EGL_OPENGL_API)");
  if (eglMakeCurrent(display_->handle(), EGL_NO_SURFACE, EGL_NO_SURFACE,
                     static_cast<EGLContext>(context_)) != EGL_TRUE) {
    throw_egl("eglMakeCurrent (is the context still current on another thread?)");
  }
}

void EglContext::release() {
  if (!is_current()) return;
  if (eglMakeCurrent(display_->handle(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT) !=
      EGL_TRUE) {
    throw_egl("eglMakeCurrent(EGL_NO_CONTEXT)");
  }
}

}  // namespace langground::render
