// Whole-scenario validation: every problem is collected, so one error names them all.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "server/sim/distractors.h"
#include "server/sim/scenario.h"

namespace langground::sim {

namespace {

class Problems {
 public:
  template <typename T>
  void check(bool ok, const std::string& field, const T& value, const std::string& rule) {
    if (ok) return;
    std::ostringstream m;
    m << field << " = " << value << ": " << rule;
    list_.push_back(m.str());
  }
  void throw_if_any() const {
    if (list_.empty()) return;
    std::ostringstream m;
    m << list_.size() << " problem(s): ";
    for (size_t i = 0; i < list_.size(); ++i) m << (i ? "; " : "") << list_[i];
    throw std::invalid_argument(m.str());
  }

 private:
  std::vector<std::string> list_;
};

bool is_lump_name(const std::string& n) {
  if (n.empty() || n.size() > 8) return false;
  for (char c : n)
    if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) ||
          c == '_' || c == '-'))
      return false;
  return true;
}

constexpr int kMaxObjects = 16;
bool object_count_in_range(const Layout& l) { return l.object_count >= 1 && l.object_count <= kMaxObjects; }

std::string shown(double v) {  // as the field values print: 308, not 308.000000
  std::ostringstream m;
  m << v;
  return m.str();
}

bool inside(const Room& r, double x, double y, double margin) {
  return x - margin >= r.x0 && x + margin <= r.x1 && y - margin >= r.y0 && y + margin <= r.y1;
}

// A Poisson (Hard) region: inside the room, and room enough for dart throwing to place the agent
// and every object min_spacing apart.
void check_poisson_region(Problems& p, const Scenario& s, const Layout& l, const std::string& f,
                          double max_radius) {
  const double sp = l.min_spacing;
  p.check(sp > 2 * max_radius && sp < 1e4, f + ".poisson.min_spacing", sp,
          "must exceed twice the largest object radius");
  p.check(sp > s.rewards.reach_distance, f + ".poisson.min_spacing", sp,
          "must exceed the reach distance, or episodes would end at spawn");
  const std::string region = "[" + shown(l.region_x0) + ", " + shown(l.region_x1) + "] x [" +
                             shown(l.region_y0) + ", " + shown(l.region_y1) + "]";
  const bool ordered = l.region_x0 <= l.region_x1 && l.region_y0 <= l.region_y1;
  p.check(ordered, f + ".poisson.x_range/y_range", region, "a range's min exceeds its max");
  p.check(inside(s.room, l.region_x0, l.region_y0, max_radius) && inside(s.room, l.region_x1, l.region_y1, max_radius),
          f + ".poisson.x_range/y_range", region, "must lie inside the room with room for the largest object");
  if (!ordered || !object_count_in_range(l)) return;  // reported; the bounds would mislead
  const int points = l.object_count + 1;
  const double w = l.region_x1 - l.region_x0, h = l.region_y1 - l.region_y0;
  // Dart throwing needs slack: the discs of radius spacing/2 must cover well under the area.
  p.check(points * M_PI * sp * sp / 4 < 0.6 * (w + sp) * (h + sp), f + ".poisson.min_spacing", sp,
          "too large for " + std::to_string(points) + " points in the region");
  // That bound is loose for a thin region (its margin of spacing/2 is most of the area). Across a
  // side shorter than the spacing, two points differ by at most that side, so along the other they
  // lie at least sqrt(spacing^2 - side^2) apart: n points need n - 1 such gaps (two: the diagonal).
  // A region that passes can still be too tight for dart throwing; a reset then keeps the env on
  // its older version (the server's reset_env).
  auto check_span = [&](double along, double across, const char* axis) {
    if (across >= sp) return;
    const double gap = std::sqrt(sp * sp - across * across);
    p.check((points - 1) * gap <= along, f + ".poisson.min_spacing", sp,
            "too large for " + std::to_string(points) + " points in a " + shown(w) + " x " + shown(h) +
                " region: across its " + shown(across) + " each next point lies sqrt(spacing^2 - " +
                shown(across) + "^2) = " + shown(gap) + " further along " + axis + ", " +
                shown((points - 1) * gap) + " for all of them against its " + shown(along));
  };
  check_span(w, h, "x");
  check_span(h, w, "y");
}

void check_layout(Problems& p, const Scenario& s, const Layout& l, const std::string& name,
                  double max_radius) {
  const std::string f = "layouts." + name;
  p.check(object_count_in_range(l), f + ".object_count", l.object_count,
          "must be in [1, " + std::to_string(kMaxObjects) + "]");
  p.check(!l.agent_angles_deg.empty(), f + ".agent_angles_deg", "[]", "needs at least one heading");
  for (double a : l.agent_angles_deg)
    p.check(std::isfinite(a) && std::abs(a) <= 360, f + ".agent_angles_deg", a, "must be in [-360, 360] degrees");
  if (l.poisson) {
    check_poisson_region(p, s, l, f, max_radius);
    return;
  }
  p.check(static_cast<int>(l.slot_y.size()) >= l.object_count, f + ".slot_y (count)",
          l.slot_y.size(), "needs at least object_count slots");
  p.check(l.x_min <= l.x_max, f + ".x_range", std::to_string(l.x_min) + ".." + std::to_string(l.x_max),
          "min must not exceed max");
  p.check(inside(s.room, l.agent.x, l.agent.y, s.agent.radius), f + ".agent",
          "(" + std::to_string(l.agent.x) + ", " + std::to_string(l.agent.y) + ")",
          "must be inside the room");
  for (size_t k = 0; k < l.slot_y.size(); ++k) {
    const std::string slot = f + ".slot_y[" + std::to_string(k) + "]";
    p.check(inside(s.room, l.x_min, l.slot_y[k], max_radius) && inside(s.room, l.x_max, l.slot_y[k], max_radius),
            slot, l.slot_y[k], "object spawn must be inside the room");
    for (size_t j = 0; j < k; ++j)
      p.check(std::abs(l.slot_y[k] - l.slot_y[j]) >= 2 * max_radius, slot, l.slot_y[k],
              "overlaps slot " + std::to_string(j));
    // The nearest possible spawn point must be out of reach at the start.
    const double dx = std::max(0.0, std::max(l.x_min - l.agent.x, l.agent.x - l.x_max));
    const double dy = l.slot_y[k] - l.agent.y;
    p.check(std::hypot(dx, dy) > s.rewards.reach_distance, slot, l.slot_y[k],
            "spawn point within reach of the agent's start");
  }
}

void check_instructions(Problems& p, const Scenario& s, const std::vector<Instruction>& list,
                        const std::string& name, int max_objects) {
  for (size_t i = 0; i < list.size(); ++i) {
    const Instruction& ins = list[i];
    const std::string f = "instructions." + name + "[" + std::to_string(i) + "]";
    p.check(!ins.text.empty(), f + ".text", "\"\"", "must not be empty");
    p.check(!ins.targets.empty(), f + ".targets", "[]", "instruction has no valid target");
    std::set<int> seen;
    for (int t : ins.targets) {
      bool valid = t >= 0 && t < static_cast<int>(s.classes.size());
      p.check(valid, f + ".targets", t, "class index out of range");
      if (!valid) continue;
      p.check(seen.insert(t).second, f + ".targets", s.classes[t].name, "listed twice");
      const size_t candidates = distractor_candidates(s, ins, t).size();
      p.check(static_cast<int>(candidates) >= max_objects - 1, f + ".targets", s.classes[t].name,
              "only " + std::to_string(candidates) + " distractor classes possible, need " +
                  std::to_string(max_objects - 1));
    }
  }
}

}  // namespace

void validate_scenario(const Scenario& s) {
  Problems p;
  p.check(!s.name.empty(), "name", "\"\"", "must not be empty");
  // Below int's maximum: every edit assigns the version after it.
  p.check(s.version >= 1 && s.version < std::numeric_limits<int>::max(), "version", s.version,
          "must be in [1, " + std::to_string(std::numeric_limits<int>::max() - 1) + "]");
  // Room.
  p.check(s.room.x1 - s.room.x0 >= 64 && s.room.x1 - s.room.x0 <= 32768, "room.x1 - room.x0",
          s.room.x1 - s.room.x0, "room width must be in [64, 32768]");
  p.check(s.room.y1 - s.room.y0 >= 64 && s.room.y1 - s.room.y0 <= 32768, "room.y1 - room.y0",
          s.room.y1 - s.room.y0, "room depth must be in [64, 32768]");
  p.check(s.room.ceiling_z - s.room.floor_z > s.agent.eye_height, "room.ceiling_z", s.room.ceiling_z,
          "ceiling must be above the agent's eye");
  for (auto [field, z] : {std::pair<const char*, double>{"room.floor_z", s.room.floor_z}, {"room.ceiling_z", s.room.ceiling_z}})
    p.check(std::abs(z) <= 32768, field, z, "must be in [-32768, 32768] (map units)");
  p.check(s.room.light_level >= 0 && s.room.light_level <= 255, "room.light_level",
          s.room.light_level, "must be in [0, 255]");
  p.check(is_lump_name(s.room.wall_texture), "room.wall_texture", s.room.wall_texture, "not a WAD name");
  p.check(is_lump_name(s.room.floor_flat), "room.floor_flat", s.room.floor_flat, "not a WAD name");
  p.check(is_lump_name(s.room.ceiling_flat), "room.ceiling_flat", s.room.ceiling_flat, "not a WAD name");
  // Agent, episode, rewards.
  p.check(s.agent.radius > 0 && s.agent.radius <= 64, "agent.radius", s.agent.radius, "must be in (0, 64]");
  p.check(s.agent.eye_height > 0 && s.agent.eye_height <= 1024, "agent.eye_height", s.agent.eye_height,
          "must be in (0, 1024]");
  p.check(s.max_steps >= 1 && s.max_steps <= 100000, "episode.max_steps", s.max_steps, "must be in [1, 100000]");
  p.check(s.tics_per_action >= 1 && s.tics_per_action <= 350, "episode.tics_per_action",
          s.tics_per_action, "must be in [1, 350]");
  for (auto [field, v] : {std::pair<const char*, double>{"rewards.correct", s.rewards.correct},
                          {"rewards.wrong", s.rewards.wrong}, {"rewards.living", s.rewards.living}})
    p.check(std::isfinite(v) && std::abs(v) <= 1e6, field, v, "must be finite and |r| <= 1e6");
  p.check(s.rewards.reach_distance > 0 && s.rewards.reach_distance < 1000, "rewards.reach_distance",
          s.rewards.reach_distance, "must be in (0, 1000)");
  // Classes.
  p.check(!s.classes.empty(), "classes", "[]", "needs at least one object class");
  std::set<std::string> names;
  double max_radius = 0;
  for (size_t i = 0; i < s.classes.size(); ++i) {
    const ObjectClass& c = s.classes[i];
    const std::string f = "classes[" + std::to_string(i) + "]";
    p.check(!c.name.empty(), f + ".name", "\"\"", "must not be empty");
    p.check(names.insert(c.name).second, f + ".name", c.name, "duplicate class name");
    p.check(c.sprite.size() == 4 && is_lump_name(c.sprite), f + ".sprite", c.sprite,
            "must be a 4-character sprite name");
    p.check(c.radius > 0 && c.radius <= 64, f + ".radius", c.radius, "must be in (0, 64]");
    // Bounded so that the superlative margin's size + 100 cannot overflow.
    p.check(c.size >= 0 && c.size <= 1000000, f + ".size", c.size, "must be in [0, 1000000]");
    p.check(!c.frames.empty(), f + ".frames", "[]", "needs at least one frame");
    for (size_t k = 0; k < c.frames.size(); ++k) {
      const SpriteFrame& fr = c.frames[k];
      const std::string ff = f + ".frames[" + std::to_string(k) + "]";
      p.check(fr.letter >= 'A' && fr.letter <= 'Z', ff + ".letter", fr.letter, "must be A..Z");
      p.check(c.frames.size() == 1 ? (fr.tics == -1 || fr.tics >= 1) : (fr.tics >= 1 && fr.tics <= 1000),
              ff + ".tics", fr.tics, "must be >= 1 (or -1 for a single still frame)");
    }
    max_radius = std::max(max_radius, c.radius);
  }
  // Layouts and instructions.
  check_layout(p, s, s.easy, "easy", max_radius);
  check_layout(p, s, s.medium, "medium", max_radius);
  check_layout(p, s, s.hard, "hard", max_radius);
  // The most objects a layout places, over the counts in range: one out of range is reported
  // above and would only repeat itself as every instruction's shortage of distractors.
  int max_objects = 1;
  for (const Layout* l : {&s.easy, &s.medium, &s.hard})
    if (object_count_in_range(*l)) max_objects = std::max(max_objects, l->object_count);
  p.check(!s.train.empty(), "instructions.train", "[]", "needs at least one instruction");
  check_instructions(p, s, s.train, "train", max_objects);
  check_instructions(p, s, s.test, "test", max_objects);
  p.throw_if_any();
}

}  // namespace langground::sim
