#include "server/sim/env.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "server/sim/distractors.h"
#include "server/sim/random.h"

namespace langground::sim {

namespace {

// Dart throwing: n points with pairwise spacing >= min_spacing in the layout's region.
// Restarts from scratch when a point cannot be placed, so the result depends only on the RNG.
std::vector<Point2> poisson_points(std::mt19937_64& rng, const Layout& l, int n) {
  constexpr int kTriesPerPoint = 2000;
  const double min_sq = l.min_spacing * l.min_spacing;
  std::vector<Point2> pts;
  for (int restart = 0; restart < 1000; ++restart) {
    pts.clear();
    for (int tries = 0; static_cast<int>(pts.size()) < n && tries < kTriesPerPoint * n; ++tries) {
      Point2 p{uniform_real(rng, l.region_x0, l.region_x1), uniform_real(rng, l.region_y0, l.region_y1)};
      bool ok = true;
      for (const Point2& q : pts)
        if ((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) < min_sq) { ok = false; break; }
      if (ok) pts.push_back(p);
    }
    if (static_cast<int>(pts.size()) == n) return pts;
  }
  throw std::runtime_error("cannot place " + std::to_string(n) + " points with spacing " +
                           std::to_string(l.min_spacing) + " in the hard layout's region");
}

}  // namespace

Env::Env(std::shared_ptr<const Scenario> scenario, const EnvConfig& config)
    : scenario_(std::move(scenario)), config_(config), rng_(config.seed) {
  if (!scenario_) throw std::invalid_argument("Env: scenario is null");
  if (scenario_->instructions(config_.split).empty())
    throw std::invalid_argument(std::string("Env: scenario '") + scenario_->name + "' has no " +
                                to_string(config_.split) + " instructions");
  living_reward_ = std::isnan(config_.living_reward) ? scenario_->rewards.living : config_.living_reward;
  if (!std::isfinite(living_reward_))
    throw std::invalid_argument("Env: living reward " + std::to_string(living_reward_) + " is not finite");
  solids_.reserve(16);
  reset();
}

const Instruction& Env::instruction() const {
  return scenario_->instructions(config_.split)[state_.instruction_index];
}

// What a reset changes before the episode is laid out. A layout that throws (a Poisson region
// an edited version cannot fill) puts these back, and the episode state is written only after the
// last draw that can throw, so a failed reset leaves the env as it was.
struct Env::ResetRollback {
  template <class Fn>
  static void run(Env& env, Fn&& start) {
    ResetRollback before(env);
    try {
      start();
    } catch (...) {
      before.restore();
      throw;
    }
  }
  explicit ResetRollback(Env& env)
      : env(env), scenario(env.scenario_), pending(env.pending_scenario_), rng(env.rng_),
        seed(env.config_.seed), living_reward(env.living_reward_) {}
  void restore() {
    env.scenario_ = std::move(scenario);
    env.pending_scenario_ = std::move(pending);
    env.rng_ = rng;
    env.config_.seed = seed;
    env.living_reward_ = living_reward;
  }
  Env& env;
  std::shared_ptr<const Scenario> scenario, pending;
  std::mt19937_64 rng;
  uint64_t seed;
  double living_reward;
};

void Env::reset(uint64_t seed) {
  ResetRollback::run(*this, [&] {
    rng_.seed(seed);
    config_.seed = seed;
    start_episode();
  });
}

void Env::reset() {
  ResetRollback::run(*this, [&] { start_episode(); });
}

void Env::set_scenario_at_reset(std::shared_ptr<const Scenario> scenario) {
  if (!scenario) throw std::invalid_argument("set_scenario_at_reset: scenario is null");
  if (scenario->instructions(config_.split).empty())
    throw std::invalid_argument(std::string("scenario '") + scenario->name + "' has no " +
                                to_string(config_.split) + " instructions");
  pending_scenario_ = std::move(scenario);
}

void Env::adopt_pending_scenario() {
  if (!pending_scenario_) return;
  scenario_ = std::move(pending_scenario_);
  pending_scenario_.reset();
  living_reward_ = std::isnan(config_.living_reward) ? scenario_->rewards.living : config_.living_reward;
}

void Env::start_episode() {
  adopt_pending_scenario();
  const auto& list = scenario_->instructions(config_.split);
  const Layout& layout = scenario_->layout(config_.difficulty);
  const int ins_index = static_cast<int>(uniform_int(rng_, 0, static_cast<int64_t>(list.size()) - 1));
  const Instruction& ins = list[ins_index];
  const int correct_class = ins.targets[uniform_int(rng_, 0, static_cast<int64_t>(ins.targets.size()) - 1)];
  const int correct_slot = static_cast<int>(uniform_int(rng_, 0, layout.object_count - 1));
  std::vector<int> distractors = draw_classes(ins, correct_class);
  std::vector<int> classes;
  classes.reserve(layout.object_count);
  for (int k = 0, d = 0; k < layout.object_count; ++k)
    classes.push_back(k == correct_slot ? correct_class : distractors[d++]);
  place_agent_and_objects(classes, ins_index, correct_slot);
}

void Env::reset_with_objects(const std::vector<int>& classes, int correct_slot, int instruction_index) {
  ResetRollback::run(*this, [&] { start_episode_with(classes, correct_slot, instruction_index); });
}

void Env::start_episode_with(const std::vector<int>& classes, int correct_slot, int instruction_index) {
  adopt_pending_scenario();
  const Layout& layout = scenario_->layout(config_.difficulty);
  const auto& list = scenario_->instructions(config_.split);
  if (static_cast<int>(classes.size()) != layout.object_count)
    throw std::invalid_argument("reset_with_objects: " + std::to_string(classes.size()) +
                                " classes given, the layout has " + std::to_string(layout.object_count) + " slots");
  for (int c : classes)
    if (c < 0 || c >= static_cast<int>(scenario_->classes.size()))
      throw std::invalid_argument("reset_with_objects: class index " + std::to_string(c) + " out of range");
  if (correct_slot < 0 || correct_slot >= layout.object_count)
    throw std::invalid_argument("reset_with_objects: correct slot " + std::to_string(correct_slot) + " out of range");
  if (instruction_index < 0 || instruction_index >= static_cast<int>(list.size()))
    throw std::invalid_argument("reset_with_objects: instruction index " + std::to_string(instruction_index) +
                                " out of range [0, " + std::to_string(list.size()) + ")");
  place_agent_and_objects(classes, instruction_index, correct_slot);
}

std::vector<int> Env::draw_classes(const Instruction& ins, int correct_class) {
  std::vector<int> candidates = distractor_candidates(*scenario_, ins, correct_class);
  const int need = scenario_->layout(config_.difficulty).object_count - 1;
  if (static_cast<int>(candidates.size()) < need)
    throw std::logic_error("instruction '" + ins.text + "' has too few distractor classes");
  // Partial Fisher-Yates: the first `need` entries become a uniform draw without replacement.
  for (int i = 0; i < need; ++i) {
    const int j = static_cast<int>(uniform_int(rng_, i, static_cast<int64_t>(candidates.size()) - 1));
    std::swap(candidates[i], candidates[j]);
  }
  candidates.resize(need);
  return candidates;
}

void Env::place_agent_and_objects(const std::vector<int>& classes, int instruction_index, int correct_slot) {
  const Layout& layout = scenario_->layout(config_.difficulty);
  const int n = static_cast<int>(classes.size());
  const double heading = layout.agent_angles_deg[uniform_int(rng_, 0, static_cast<int64_t>(layout.agent_angles_deg.size()) - 1)];
  std::vector<Point2> pts;
  if (layout.poisson) pts = poisson_points(rng_, layout, n + 1);  // the last draw that can throw
  state_ = EpisodeState{};
  state_.instruction_index = instruction_index;
  state_.correct_slot = correct_slot;
  state_.objects.resize(n);
  if (layout.poisson) {
    state_.agent.x = pts[0].x;
    state_.agent.y = pts[0].y;
    for (int k = 0; k < n; ++k) state_.objects[k] = {classes[k], pts[k + 1].x, pts[k + 1].y};
  } else {
    state_.agent.x = layout.agent.x;
    state_.agent.y = layout.agent.y;
    for (int k = 0; k < n; ++k) {
      const double x = static_cast<double>(uniform_int(rng_, static_cast<int64_t>(std::llround(layout.x_min)),
                                                       static_cast<int64_t>(std::llround(layout.x_max))));
      state_.objects[k] = {classes[k], x, layout.slot_y[k]};
    }
  }
  state_.agent.angle = degrees_to_bam(heading);
  rebuild_solids();
}

void Env::rebuild_solids() {
  solids_.clear();
  for (const PlacedObject& o : state_.objects) {
    const ObjectClass& c = scenario_->classes[o.class_index];
    if (c.solid) solids_.push_back({o.x, o.y, c.radius});
  }
}

StepOutcome Env::step(int action) {
  if (action < 0 || action >= kNumActions)
    throw std::invalid_argument("invalid action " + std::to_string(action) +
                                " (expected 0 = turn left, 1 = turn right, 2 = move forward)");
  if (done())
    throw std::logic_error("step after the episode ended (step " + std::to_string(state_.step) +
                           ", " + (state_.terminated ? "terminated" : "truncated") + "); call reset()");
  const Scenario& s = *scenario_;
  for (int t = 0; t < s.tics_per_action; ++t) {
    tic_agent(state_.agent, action, s.agent.radius, s.room, solids_);
    ++state_.tic;
  }
  ++state_.step;
  StepOutcome out;
  out.reward = living_reward_;
  const double reach_sq = s.rewards.reach_distance * s.rewards.reach_distance;
  auto dist_sq = [&](const PlacedObject& o) {
    const double dx = o.x - state_.agent.x, dy = o.y - state_.agent.y;
    return dx * dx + dy * dy;
  };
  if (dist_sq(state_.objects[state_.correct_slot]) <= reach_sq) {
    out.reward = s.rewards.correct;
    out.terminated = out.success = true;
    out.reached_slot = state_.correct_slot;
  } else {
    for (int k = 0; k < static_cast<int>(state_.objects.size()); ++k)
      if (k != state_.correct_slot && dist_sq(state_.objects[k]) <= reach_sq) {
        out.reward = s.rewards.wrong;
        out.terminated = true;
        out.reached_slot = k;
        break;
      }
  }
  out.truncated = !out.terminated && state_.step >= s.max_steps;
  state_.terminated = out.terminated;
  state_.truncated = out.truncated;
  state_.success = out.success;
  return out;
}

}  // namespace langground::sim
