#include "tests/trainer/local_frame_source.h"

#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/sim/env.h"
#include "server/sim/scenario.h"

namespace langground::trainer {

LocalFrameSource::LocalFrameSource(const LocalSourceOptions& o)
    : width_(o.width), height_(o.height), seed_(o.seed) {
  auto scenario = std::make_shared<const sim::Scenario>(sim::benchmark_scenario());
  sim::EnvConfig config;
  config.difficulty = sim::parse_difficulty(o.difficulty);
  config.split = sim::parse_split(o.split);
  config.seed = o.seed;
  auto assets = render::Assets::load(o.wad_path.empty() ? render::default_wad_path() : o.wad_path,
                                     *scenario);
  renderer_ = render::make_renderer(render::Backend::kSoftware, assets, scenario, o.width, o.height);
  env_ = std::make_unique<sim::Env>(scenario, config);
  rgb_.resize(size_t(o.width) * size_t(o.height) * 3);
}

LocalFrameSource::~LocalFrameSource() = default;

void LocalFrameSource::draw(uint8_t* frame) {
  renderer_->render(env_->state(), rgb_.data());
  resize_rgb_to_chw(rgb_.data(), height_, width_, height_, width_, frame);
}

void LocalFrameSource::reset(uint8_t* frame) {
  // As the SDK source does: the first episode is seeded, later ones continue the env's stream.
  if (first_) env_->reset(seed_);
  else env_->reset();
  first_ = false;
  draw(frame);
}

bool LocalFrameSource::step(int action, uint8_t* frame) {
  env_->step(action);
  draw(frame);
  return env_->done();
}

}  // namespace langground::trainer
