// Doom player physics per tic (G_BuildTiccmd turning, P_Thrust, P_XYMovement with P_TryMove box
// collision against things and P_SlideMove against walls, friction and stop speed).
#include "server/sim/kinematics.h"

#include <algorithm>
#include <cmath>

namespace langground::sim {

double bam_to_radians(BinaryAngle a) { return static_cast<double>(a) * (2.0 * M_PI / 4294967296.0); }
double bam_to_degrees(BinaryAngle a) { return static_cast<double>(a) * (360.0 / 4294967296.0); }
BinaryAngle degrees_to_bam(double deg) {
  double turns = deg / 360.0;
  turns -= std::floor(turns);
  return static_cast<BinaryAngle>(static_cast<uint64_t>(std::llround(turns * 4294967296.0)) & 0xFFFFFFFFu);
}

namespace {

struct Mover {
  AgentState& a;
  double r;
  const Room& room;
  const std::vector<Obstacle>& solids;

  // P_TryMove: the move succeeds unless the agent's box would cross a wall or overlap a solid's box.
  bool try_move(double nx, double ny) {
    if (nx - r < room.x0 || nx + r > room.x1 || ny - r < room.y0 || ny + r > room.y1) return false;
    for (const Obstacle& o : solids) {
      const double block = o.radius + r;
      if (std::abs(o.x - nx) < block && std::abs(o.y - ny) < block) return false;
    }
    a.x = nx;
    a.y = ny;
    return true;
  }

  // Fraction of the move (mx, my) at which the agent's leading box edge meets a wall, and whether
  // that wall runs along y (vertical on the map) or along x. Things are not traced (as in Doom).
  double wall_fraction(double mx, double my, bool& vertical) const {
    double best = 2.0;
    if (mx > 0) { double f = (room.x1 - (a.x + r)) / mx; if (f < best) { best = f; vertical = true; } }
    if (mx < 0) { double f = (room.x0 - (a.x - r)) / mx; if (f < best) { best = f; vertical = true; } }
    if (my > 0) { double f = (room.y1 - (a.y + r)) / my; if (f < best) { best = f; vertical = false; } }
    if (my < 0) { double f = (room.y0 - (a.y - r)) / my; if (f < best) { best = f; vertical = false; } }
    return best;
  }

  // Try the two axis moves; if neither moves the agent, it is stuck against a thing and loses its
  // momentum (the engine's behaviour, measured: walking into a column stops 0.63 short of contact).
  void stairstep() {
    const double x0 = a.x, y0 = a.y;
    if (a.mom_y == 0 || !try_move(a.x, a.y + a.mom_y)) {
      if (a.mom_x == 0 || !try_move(a.x + a.mom_x, a.y)) {
        if (a.x == x0 && a.y == y0) a.mom_x = a.mom_y = 0;
      }
    }
  }

  // P_SlideMove: move up to the wall (minus a fudge), then slide the rest along it.
  void slide() {
    for (int hit = 0; hit < 3; ++hit) {
      bool vertical = false;
      double frac = wall_fraction(a.mom_x, a.mom_y, vertical);
      if (frac > 1.0) return stairstep();  // blocked by a thing: stay put, keep momentum
      frac -= Kinematics::kSlideFudge;
      if (frac > 0 && !try_move(a.x + a.mom_x * frac, a.y + a.mom_y * frac)) return stairstep();
      double rest = 1.0 - (frac + Kinematics::kSlideFudge);
      rest = std::min(rest, 1.0);
      if (rest <= 0) return;
      double tx = a.mom_x * rest, ty = a.mom_y * rest;
      if (vertical) tx = 0; else ty = 0;  // P_HitSlideLine on an axis-aligned line
      a.mom_x = tx;
      a.mom_y = ty;
      if (try_move(a.x + tx, a.y + ty)) return;
    }
    stairstep();
  }
};

}  // namespace

void tic_agent(AgentState& a, int action, double agent_radius, const Room& room,
               const std::vector<Obstacle>& solids) {
  // Turning: slow for the first kSlowTurnTics tics a turn is held, then fast.
  if (action == kTurnLeft || action == kTurnRight) {
    ++a.turn_held;
    const BinaryAngle amount = a.turn_held <= Kinematics::kSlowTurnTics ? Kinematics::kSlowTurn
                                                                        : Kinematics::kFastTurn;
    a.angle += action == kTurnLeft ? amount : static_cast<BinaryAngle>(0u - amount);
  } else {
    a.turn_held = 0;
  }
  const bool thrusting = action == kMoveForward;
  if (thrusting) {
    const double th = bam_to_radians(a.angle);
    a.mom_x += Kinematics::kThrustPerTic * std::cos(th);
    a.mom_y += Kinematics::kThrustPerTic * std::sin(th);
  }
  // The view bob follows the momentum of this tic (P_CalcHeight runs after the thrust).
  a.last_move = std::hypot(a.mom_x, a.mom_y);
  if (a.mom_x != 0 || a.mom_y != 0) {
    Mover m{a, agent_radius, room, solids};
    if (!m.try_move(a.x + a.mom_x, a.y + a.mom_y)) m.slide();
  }
  // Friction, or a full stop once slow and no movement is commanded.
  if (!thrusting && std::abs(a.mom_x) < Kinematics::kStopSpeed && std::abs(a.mom_y) < Kinematics::kStopSpeed) {
    a.mom_x = a.mom_y = 0;
  } else {
    a.mom_x *= Kinematics::kFriction;
    a.mom_y *= Kinematics::kFriction;
  }
}

double eye_z(const AgentState& a, double eye_height, int64_t tic) {
  const double bob = std::min(0.25 * a.last_move * a.last_move, 16.0);
  return eye_height + bob / 2 * std::sin(2.0 * M_PI * static_cast<double>(tic - 21) / 20.0);
}

}  // namespace langground::sim
