// The shape of a representation model, stored in its checkpoints (torch-free header).
#pragma once

#include <cstdint>
#include <string>

namespace langground::trainer {

struct ModelConfig {
  std::string kind = "draw";  // "draw" (beta-DRAW) or "vae" (non-recurrent baseline)
  int64_t channels = 3, height = 64, width = 64;
  int64_t steps = 10;       // DRAW glimpses T
  int64_t glimpse = 15;     // DRAW attention grid N (per colour plane)
  int64_t enc_hidden = 512;  // DRAW encoder LSTM; VAE: unused
  int64_t dec_hidden = 512;  // DRAW decoder LSTM; VAE: unused
  int64_t z_per_step = 50;   // DRAW latent per step; the VAE's latent is steps * z_per_step
  int64_t latent_dim() const { return steps * z_per_step; }

  std::string to_json() const;
  static ModelConfig from_json(const std::string& text);  // throws on bad values
  void validate() const;
};

}  // namespace langground::trainer
