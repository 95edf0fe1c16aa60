// One env hosted by the server: the simulator, its renderer and who owns it. Touched by one thread
// at a time: the worker its slot maps to, or (software-rendered single-env steps) the DDS receive
// thread while it holds that worker's exec lock with nothing queued; an EGL env only ever by its
// worker, since its context stays on one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "server/render/renderer.h"
#include "server/sim/env.h"

namespace langground::wire {
class Observation;
}

namespace langground::service {

struct EnvSession {
  EnvSession(uint64_t env_id, uint64_t owner, std::shared_ptr<const sim::Scenario> scenario,
             const sim::EnvConfig& config, std::unique_ptr<render::Renderer> renderer)
      : id(env_id), owner(owner), env(scenario, config), renderer(std::move(renderer)),
        drawn_scenario(std::move(scenario)) {}

  uint64_t id;
  uint64_t owner;
  sim::Env env;
  std::unique_ptr<render::Renderer> renderer;
  bool needs_reset = true;  // no episode started yet
  uint64_t episodes = 0;
  // The scenario version the renderer draws (rebuilt when a reset adopts a newer one), and the
  // scenario-command generation last looked at (see ScenarioCommands::generation).
  std::shared_ptr<const sim::Scenario> drawn_scenario;
  uint64_t scenario_generation = 0;
};

// Renders the env's current state into obs (reusing obs's buffers) and fills the instruction,
// step counter, scenario version, step limit and ground truth. reward/flags are set by the caller.
void fill_observation(EnvSession& session, wire::Observation& obs);

}  // namespace langground::service
