// The frozen representation for the policy: a trained beta-DRAW (or VAE) checkpoint loaded once,
// frames in, the concatenated posterior means out (10 steps x 50 = 500 floats per frame).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <ATen/core/Tensor.h>

#include "trainer/model_config.h"

namespace langground::trainer {

class LatentModel;

class Encoder {
 public:
  // Throws std::runtime_error for a missing or damaged checkpoint.
  explicit Encoder(const std::string& checkpoint_path);
  ~Encoder();
  Encoder(Encoder&&) noexcept;
  Encoder& operator=(Encoder&&) noexcept;

  // frames: [B, C, H, W], uint8 (0..255) or floating point in [0, 1] -> [B, latent_dim()] float.
  // Runs in inference mode and changes no model state, so several threads may share one
  // Encoder. It turns on flush-to-zero for denormals in the calling thread (the attention
  // filters' tails are 2.4x slower as denormals), which stays on for that thread.
  at::Tensor encode(const at::Tensor& frames) const;
  int64_t latent_dim() const;
  const ModelConfig& config() const;

 private:
  std::shared_ptr<LatentModel> model_;
};

struct EncodeOptions {
  std::string checkpoint, data_dir, out_path;  // out: .npy, float32 [frames, latent]
  int64_t batch = 64;
  bool progress = true;
};
// Encodes every frame of the dataset; returns the number of frames written.
int64_t encode_dataset(const EncodeOptions& options);

// Writes a little-endian float32 .npy file of shape [rows, cols] atomically.
void write_npy_f32(const std::string& path, const float* data, int64_t rows, int64_t cols);

}  // namespace langground::trainer
