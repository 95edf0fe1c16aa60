// The render interface shared by both backends: draw an episode state as the agent sees it into
// a caller-owned RGB buffer (row-major, top row first, 3 bytes per pixel, width*height*3 bytes).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "server/render/assets.h"
#include "server/sim/env.h"

namespace langground::render {

enum class Backend { kSoftware, kEgl };
const char* to_string(Backend b);
Backend parse_backend(const std::string& text);  // "software" | "egl"; throws naming the value

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual void render(const sim::EpisodeState& state, uint8_t* rgb) = 0;
  virtual Backend backend() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }

 protected:
  Renderer(int width, int height) : width_(width), height_(height) {}
  int width_, height_;
};

// Throws std::invalid_argument for sizes outside [kMinSize, kMaxSize] and std::runtime_error if
// the backend cannot start (e.g. no EGL display), with the reason.
constexpr int kMinSize = 8;
constexpr int kMaxSize = 4096;
std::unique_ptr<Renderer> make_renderer(Backend backend, std::shared_ptr<const Assets> assets,
                                        std::shared_ptr<const sim::Scenario> scenario, int width,
                                        int height);

}  // namespace langground::render
