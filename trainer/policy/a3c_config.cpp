#include "trainer/policy/a3c_config.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace langground::trainer {

void A3CConfig::validate() const {
  auto bad = [](const std::string& f, double v, const std::string& rule) {
    throw std::invalid_argument("A3C config: " + f + " = " + std::to_string(v) + ": " + rule);
  };
  if (workers < 1 || workers > 64) bad("workers", workers, "must be in [1, 64]");
  if (envs_per_worker < 1 || envs_per_worker > 1024) bad("envs_per_worker", envs_per_worker, "must be in [1, 1024]");
  if (threads_per_worker < 0) bad("threads_per_worker", threads_per_worker, "must be >= 0 (0: cores / workers)");
  if (rollout < 1 || rollout > 1000) bad("rollout", rollout, "must be in [1, 1000]");
  if (!(gamma > 0 && gamma <= 1)) bad("gamma", gamma, "must be in (0, 1]");
  if (!(tau >= 0 && tau <= 1)) bad("tau", tau, "must be in [0, 1]");
  if (!(entropy_coef >= 0)) bad("entropy_coef", entropy_coef, "must be >= 0");
  if (!(value_coef >= 0)) bad("value_coef", value_coef, "must be >= 0");
  if (!(grad_clip > 0)) bad("grad_clip", grad_clip, "must be > 0");
  if (rollout_epochs < 1 || rollout_epochs > 32) bad("rollout_epochs", rollout_epochs, "must be in [1, 32]");
  if (!(ratio_clip > 0 && ratio_clip < 1)) bad("ratio_clip", ratio_clip, "must be in (0, 1)");
  if (!(target_coef >= 0 && target_coef <= 100)) bad("target_coef", target_coef, "must be in [0, 100]");
  if (!(lr > 0 && lr < 1)) bad("lr", lr, "must be in (0, 1)");
  if (update_order != "arrival" && update_order != "rounds")
    throw std::invalid_argument("A3C config: update_order = " + update_order + ": expected arrival or rounds");
  if (optimizer != "adam" && optimizer != "sgd")
    throw std::invalid_argument("A3C config: optimizer = " + optimizer + ": expected adam or sgd");
  if (total_steps < 1) bad("total_steps", static_cast<double>(total_steps), "must be >= 1");
  if (lr_schedule != "constant" && lr_schedule != "linear")
    throw std::invalid_argument("A3C config: lr_schedule = " + lr_schedule + ": expected constant or linear");
  if (segment_updates < 1) bad("segment_updates", static_cast<double>(segment_updates), "must be >= 1");
  // 0 would write a progress line and a log row every 50 ms, NaN none at all.
  if (!(log_every_s >= 0.05)) bad("log_every_s", log_every_s, "must be >= 0.05 seconds");
}

std::string A3CConfig::to_json() const {
  return nlohmann::json{{"workers", workers},
                        {"envs_per_worker", envs_per_worker},
                        {"threads_per_worker", threads_per_worker},
                        {"rollout", rollout},
                        {"gamma", gamma},
                        {"tau", tau},
                        {"entropy_coef", entropy_coef},
                        {"value_coef", value_coef},
                        {"grad_clip", grad_clip},
                        {"rollout_epochs", rollout_epochs},
                        {"ratio_clip", ratio_clip},
                        {"target_coef", target_coef},
                        {"update_order", update_order},
                        {"optimizer", optimizer},
                        {"lr", lr},
                        {"lr_schedule", lr_schedule},
                        {"total_steps", total_steps},
                        {"seed", seed},
                        {"segment_updates", segment_updates}}
      .dump();
}

double learning_rate_at(const A3CConfig& c, int64_t env_steps) {
  if (c.lr_schedule == "constant") return c.lr;
  const double left = 1.0 - static_cast<double>(env_steps) / static_cast<double>(c.total_steps);
  return c.lr * std::clamp(left, 0.0, 1.0);
}

}  // namespace langground::trainer
