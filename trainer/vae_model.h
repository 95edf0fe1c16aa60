// The non-recurrent baseline: a convolutional VAE with the same latent budget as beta-DRAW
// (steps * z_per_step = 500) and the same loss. Encoder 3x64x64 -> 32@32 -> 64@16 -> 128@8 ->
// 256@4 (4x4 stride-2 convolutions, ReLU) -> mu, log sigma; the decoder mirrors it.
#pragma once

#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>

#include "trainer/latent_model.h"

namespace langground::trainer {

class VaeModel : public LatentModel {
 public:
  explicit VaeModel(const ModelConfig& config);
  ModelOutput forward(const at::Tensor& x, c10::optional<at::Generator> gen,
                      bool keep_canvases = false) override;
  at::Tensor encode_means(const at::Tensor& x) override;
  at::Tensor decode(const at::Tensor& z, std::vector<at::Tensor>* canvases = nullptr) override;

 private:
  torch::nn::Sequential encoder_{nullptr}, decoder_{nullptr};
  torch::nn::Linear q_{nullptr}, expand_{nullptr};
  int64_t feat_h_ = 4, feat_w_ = 4;
};

}  // namespace langground::trainer
