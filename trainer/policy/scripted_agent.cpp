#include "trainer/policy/scripted_agent.h"

#include <cmath>

namespace langground::trainer {

double relative_bearing_deg(const GroundTruth& t, const ObjectTruth& o) {
  const double bearing = std::atan2(o.y - t.agent_y, o.x - t.agent_x) * 180.0 / M_PI;
  const double relative = std::remainder(bearing - t.agent_angle_deg, 360.0);  // [-180, 180]
  return relative == -180.0 ? 180.0 : relative;  // straight behind counts as left, as promised
}

int correct_slot_left_to_right(const GroundTruth& t) {
  const double target = relative_bearing_deg(t, t.objects.at(t.correct_slot));
  int further_left = 0;
  for (const ObjectTruth& o : t.objects) further_left += relative_bearing_deg(t, o) > target;
  return further_left;
}

void oracle_actions(const std::vector<StepResult>& obs, std::vector<int>& actions) {
  actions.resize(obs.size());
  for (size_t e = 0; e < obs.size(); ++e) {
    const GroundTruth& t = obs[e].info.truth;
    const double diff = relative_bearing_deg(t, t.objects.at(t.correct_slot));
    // A first turn is 8.8 degrees and later ones 17.6: within ~9 degrees, walking is better.
    if (std::abs(diff) <= 9.0) actions[e] = 2;
    else actions[e] = diff > 0 ? 0 : 1;  // positive = counter-clockwise = left
  }
}

}  // namespace langground::trainer
