#include "server/render/renderer.h"

#include <stdexcept>

#include "server/render/software_renderer.h"
#ifdef LANGGROUND_HAVE_EGL
#include "server/render/egl_renderer.h"
#endif

namespace langground::render {

const char* to_string(Backend b) {
  switch (b) {
    case Backend::kSoftware: return "software";
    case Backend::kEgl: return "egl";
  }
  return "unknown";
}

Backend parse_backend(const std::string& text) {
  if (text == "software") return Backend::kSoftware;
  if (text == "egl") return Backend::kEgl;
  throw std::invalid_argument("unknown render backend '" + text + "' (expected 'software' or 'egl')");
}

std::unique_ptr<Renderer> make_renderer(Backend backend, std::shared_ptr<const Assets> assets,
                                        std::shared_ptr<const sim::Scenario> scenario, int width,
                                        int height) {
  if (width < kMinSize || width > kMaxSize || height < kMinSize || height > kMaxSize)
    throw std::invalid_argument("render size " + std::to_string(width) + "x" + std::to_string(height) +
                                " outside [" + std::to_string(kMinSize) + ", " + std::to_string(kMaxSize) + "]");
  if (!assets) throw std::invalid_argument("make_renderer: no assets");
  if (!scenario) throw std::invalid_argument("make_renderer: no scenario");
  switch (backend) {
    case Backend::kSoftware:
      return std::make_unique<SoftwareRenderer>(std::move(assets), std::move(scenario), width, height);
    case Backend::kEgl:
#ifdef LANGGROUND_HAVE_EGL
      return make_egl_renderer(std::move(assets), std::move(scenario), width, height);
#else
      throw std::runtime_error("render backend 'egl' unavailable: built without EGL");
#endif
  }
  throw std::invalid_argument("make_renderer: unknown backend value");
}

}  // namespace langground::render
