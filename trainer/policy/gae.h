// Returns and generalized advantage estimates for one env's n-step rollout (torch-free).
#pragma once

#include <cstdint>

namespace langground::trainer {

// rewards[t], values[t] for t in [0, steps); done[t] != 0 when the episode ended with step t
// (nothing is bootstrapped across it); bootstrap = V(s_steps), used when the last step did not end
// the episode. `stride` lets the arrays be columns of a [steps, envs] block.
//   returns[t]    = r_t + gamma * returns[t+1]                      (n-step, bootstrapped)
//   delta_t       = r_t + gamma * V(s_{t+1}) - V(s_t)
//   advantages[t] = delta_t + gamma * tau * advantages[t+1]        (GAE; tau = 1: returns - V)
void compute_gae(const float* rewards, const float* values, const uint8_t* done, int steps,
                 int64_t stride, float bootstrap, float gamma, float tau, float* returns,
                 float* advantages);

}  // namespace langground::trainer
