#include "trainer/sdk_frame_source.h"

#include <stdexcept>

#include "langground/langground.h"

namespace langground::trainer {

namespace {

class SdkFrameSource : public FrameSource {
 public:
  SdkFrameSource(Client& client, const SdkSourceOptions& o)
      : width_(o.width), height_(o.height), seed_(o.seed) {
    EnvOptions eo;
    eo.scenario = o.scenario;
    eo.difficulty = o.difficulty;
    eo.split = o.split;
    eo.seed = o.seed;
    eo.width = o.width;
    eo.height = o.height;
    eo.server_id = o.server_id;
    env_ = std::make_unique<Env>(client.make_env(eo));
    num_actions_ = env_->spec().num_actions;
  }
  void reset(uint8_t* frame) override {
    // The first episode is seeded; later ones continue the env's own stream.
    const StepResult& r = first_ ? env_->reset(seed_) : env_->reset();
    first_ = false;
    convert(r, frame);
  }
  bool step(int action, uint8_t* frame) override {
    const StepResult& r = env_->step(action);
    convert(r, frame);
    return r.done();
  }
  int num_actions() const override { return num_actions_; }

 private:
  void convert(const StepResult& r, uint8_t* frame) const {
    const Observation& obs = r.observation;
    if (obs.rgb.size() != size_t(obs.width) * size_t(obs.height) * 3)
      throw std::runtime_error("collect: the server sent a " + std::to_string(obs.rgb.size()) +
                               "-byte frame for " + std::to_string(obs.width) + "x" +
                               std::to_string(obs.height));
    resize_rgb_to_chw(obs.rgb.data(), obs.height, obs.width, height_, width_, frame);
  }
  std::unique_ptr<Env> env_;
  int width_, height_, num_actions_ = 3;
  uint64_t seed_;
  bool first_ = true;
};

}  // namespace

std::unique_ptr<FrameSource> make_sdk_frame_source(Client& client, const SdkSourceOptions& options) {
  return std::make_unique<SdkFrameSource>(client, options);
}

}  // namespace langground::trainer
