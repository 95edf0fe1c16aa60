// Agent movement per game tic, reproducing the Doom engine's player physics as measured on the
// benchmark map: slow/fast turning, thrust + friction momentum, box collision with solid things
// and Doom's wall slide.
#pragma once

#include <cstdint>
#include <vector>

#include "server/sim/scenario.h"

namespace langground::sim {

enum Action : int { kTurnLeft = 0, kTurnRight = 1, kMoveForward = 2 };
constexpr int kNumActions = 3;

// Binary angle (Doom's BAM): 2^32 units per turn, so turn constants are exact.
using BinaryAngle = uint32_t;
double bam_to_radians(BinaryAngle a);
double bam_to_degrees(BinaryAngle a);
BinaryAngle degrees_to_bam(double deg);

struct AgentState {
  double x = 0, y = 0;
  BinaryAngle angle = 0;
  double mom_x = 0, mom_y = 0;  // momentum, map units per tic
  int turn_held = 0;            // tics a turn has been held (slow turn for the first 5)
  double last_move = 0;         // distance actually moved in the last tic (drives the view bob)
};

struct Obstacle {
  double x, y, radius;
};

// Doom's physics constants (from the engine, expressed in map units).
struct Kinematics {
  static constexpr double kThrustPerTic = 0.78125;    // forwardmove 25 * 2048 / 65536
  static constexpr double kFriction = 0.90625;        // 0xE800 / 0x10000
  static constexpr double kStopSpeed = 0.0625;        // 0x1000 / 0x10000
  static constexpr BinaryAngle kSlowTurn = 320u << 16;   // 1.7578 degrees
  static constexpr BinaryAngle kFastTurn = 640u << 16;   // 3.5156 degrees
  static constexpr int kSlowTurnTics = 5;
  static constexpr double kSlideFudge = 0x800 / 65536.0;
};

// Advance the agent by one tic holding `action`. The room is the box in `room`; `solids` are the
// blocking objects. Pickups never block.
void tic_agent(AgentState& agent, int action, double agent_radius, const Room& room,
               const std::vector<Obstacle>& solids);

// Camera height for the rendered view at `tic` (Doom's P_CalcHeight walking bob).
double eye_z(const AgentState& agent, double eye_height, int64_t tic);

}  // namespace langground::sim
