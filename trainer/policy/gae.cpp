#include "trainer/policy/gae.h"

namespace langground::trainer {

void compute_gae(const float* rewards, const float* values, const uint8_t* done, int steps,
                 int64_t stride, float bootstrap, float gamma, float tau, float* returns,
                 float* advantages) {
  float next_return = bootstrap, next_value = bootstrap, next_adv = 0.0f;
  for (int t = steps - 1; t >= 0; --t) {
    const int64_t i = t * stride;
    if (done[i]) {  // the episode ended here: the future belongs to another episode
      next_return = 0.0f;
      next_value = 0.0f;
      next_adv = 0.0f;
    }
    next_return = rewards[i] + gamma * next_return;
    const float delta = rewards[i] + gamma * next_value - values[i];
    next_adv = delta + gamma * tau * next_adv;
    returns[i] = next_return;
    advantages[i] = next_adv;
    next_value = values[i];
  }
}

}  // namespace langground::trainer
