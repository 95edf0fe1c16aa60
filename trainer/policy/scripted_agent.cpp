#include "trainer/policy/scripted_agent.h"

#include <cmath>

namespace langground::trainer {

void oracle_actions(const std::vector<StepResult>& obs, std::vector<int>& actions) {
  actions.resize(obs.size());
  for (size_t e = 0; e < obs.size(); ++e) {
    const GroundTruth& t = obs[e].info.truth;
    const ObjectTruth& goal = t.objects.at(t.correct_slot);
    const double bearing = std::atan2(goal.y - t.agent_y, goal.x - t.agent_x) * 180.0 / M_PI;
    double diff = std::remainder(bearing - t.agent_angle_deg, 360.0);  // (-180, 180]
    // A first turn is 8.8 degrees and later ones 17.6: within ~9 degrees, walking is better.
    if (std::abs(diff) <= 9.0) actions[e] = 2;
    else actions[e] = diff > 0 ? 0 : 1;  // positive = counter-clockwise = left
  }
}

}  // namespace langground::trainer
