// A FrameSource that runs the simulator and the software renderer in this test process (no
// server), the reference that frames collected through the SDK are compared with.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trainer/collector.h"

namespace langground::sim {
class Env;
}
namespace langground::render {
class Renderer;
}

namespace langground::trainer {

struct LocalSourceOptions {
  std::string difficulty = "medium";
  std::string split = "train";
  uint64_t seed = 0;
  int width = 64, height = 64;
  std::string wad_path;  // empty: the built-in default
};

class LocalFrameSource : public FrameSource {
 public:
  explicit LocalFrameSource(const LocalSourceOptions& options);
  ~LocalFrameSource() override;
  void reset(uint8_t* frame) override;
  bool step(int action, uint8_t* frame) override;

 private:
  void draw(uint8_t* frame);
  std::unique_ptr<sim::Env> env_;
  std::unique_ptr<render::Renderer> renderer_;
  std::vector<uint8_t> rgb_;
  int width_, height_;
  uint64_t seed_;
  bool first_ = true;
};

}  // namespace langground::trainer
