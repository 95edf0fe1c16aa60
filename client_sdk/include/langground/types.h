// Plain data exchanged with the SDK user: server descriptions, env options and specs,
// observations and step results (Gymnasium-like).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace langground {

// The wire protocol version this SDK speaks.
constexpr uint32_t kProtocolVersion = 4;

// What a server publishes about itself.
struct ServerInfo {
  uint64_t id = 0;
  std::string name;
  uint32_t protocol_version = 0;
  uint32_t envs_open = 0;
  uint32_t capacity = 0;
  uint32_t clients = 0;
  uint32_t workers = 0;
  uint64_t steps_served = 0;
  double steps_per_second = 0;
  uint32_t lease_ms = 0;
};

// A scenario a server offers (see Client::list_scenarios).
struct ScenarioInfo {
  std::string name;
  int version = 0;         // bumped by every change
  bool read_only = false;  // the built-in "benchmark"
  std::string summary;     // classes, instructions, steps (list only)
};

// One field edit of Client::set_scenario: a dotted path ("episode.max_steps",
// "classes[3].radius", "rewards.wrong") and a JSON value (a bare word is taken as a string).
struct FieldEdit {
  std::string key;
  std::string value;
};

struct EnvOptions {
  std::string scenario = "benchmark";
  std::string difficulty = "easy";  // easy | medium | hard
  std::string split = "train";      // train | test
  uint64_t seed = 0;
  int width = 64;
  int height = 64;
  std::string render_backend = "software";  // software | egl
  std::optional<double> living_reward;      // unset: the scenario's
  uint64_t server_id = 0;                   // 0: the embedded server if any, else the one with
                                            // the most free capacity
};

struct EnvSpec {
  int width = 0, height = 0;
  int num_actions = 0;  // actions are 0..num_actions-1 (0 turn left, 1 turn right, 2 forward)
  int max_steps = 0;
  std::string scenario, difficulty, split, render_backend;
  uint32_t scenario_version = 0;  // at create; an edit reaches the env at a reset (StepInfo has it)
};

struct ObjectTruth {
  int class_index = 0;
  std::string class_name;
  double x = 0, y = 0;
};

struct GroundTruth {
  double agent_x = 0, agent_y = 0, agent_angle_deg = 0;
  std::vector<ObjectTruth> objects;  // objects[k] is slot k
  int correct_slot = 0;
  int correct_class = 0;
  int instruction_index = 0;
};

struct Observation {
  std::vector<uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel
  int width = 0, height = 0;
  std::string instruction;
  int step = 0;  // steps taken this episode
};

struct StepInfo {
  bool success = false;  // reached the correct object
  // The slot of the object this step reached, -1 if none. With auto-reset `truth` already
  // describes the next episode, so the slot indexes the finished episode's objects.
  int reached_slot = -1;
  uint64_t episode = 0;  // episodes this env has started
  // The version of the scenario this episode runs on, and its step limit (after an auto-reset, as
  // `truth`, the new episode's). A reset adopts the newest version; an env whose newest version
  // the server cannot draw or lay out stays on the one it has (compare with
  // Client::list_scenarios to notice).
  uint32_t scenario_version = 0;
  int max_steps = 0;
  GroundTruth truth;
};

struct StepResult {
  Observation observation;
  double reward = 0;
  bool terminated = false;
  bool truncated = false;
  StepInfo info;
  bool done() const { return terminated || truncated; }
};

}  // namespace langground
