// What the representation models (beta-DRAW and the VAE baseline) share: the configuration
// stored in checkpoints, one forward pass that yields the per-sample loss terms, the
// deterministic encoder (posterior means) and the decoder.
//
// Reconstruction likelihood: Bernoulli on pixels scaled to [0, 1] (binary cross-entropy on the
// canvas logits), as in DRAW (Gregor et al. 2015) and the PyTorch DRAW/beta-VAE code the seed
// builds on. It has no variance to tune, so beta keeps the meaning it has in the seed
// (1, 20, 50, 100 against a reconstruction term summed over 3x64x64 pixels); a Gaussian with a
// fixed variance would rescale the reconstruction term, and so beta, by an arbitrary 1/sigma^2.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <c10/util/Optional.h>
#include <torch/nn/module.h>

#include "trainer/model_config.h"

namespace langground::trainer {

struct ModelOutput {
  at::Tensor recon;  // [b] -log p(x|z), summed over pixels
  at::Tensor kl;     // [b, steps] KL(q || N(0, I)) per step (VAE: [b, 1]); DRAW's no-grad means: unset
  at::Tensor mu;     // [b, latent] posterior means
  std::vector<at::Tensor> canvases;  // [b, C, H, W] logits after each step, when asked for
};

class LatentModel : public torch::nn::Module {
 public:
  explicit LatentModel(const ModelConfig& config) : config_(config) {}
  // x: [b, C, H, W] floats in [0, 1]. `gen` draws the reparametrisation noise.
  virtual ModelOutput forward(const at::Tensor& x, c10::optional<at::Generator> gen,
                              bool keep_canvases = false) = 0;
  // The frozen encoder: posterior means with the decoder fed those means. [b, latent].
  virtual at::Tensor encode_means(const at::Tensor& x) = 0;
  // z: [b, latent] -> final canvas logits [b, C, H, W]; `canvases` gets every step if given.
  virtual at::Tensor decode(const at::Tensor& z, std::vector<at::Tensor>* canvases = nullptr) = 0;
  // Completes the gradients after loss.backward() (beta-DRAW forms its weight gradients here,
  // see step_linear.h). Training code calls it between backward() and the optimizer step.
  virtual void finish_backward() {}
  const ModelConfig& config() const { return config_; }

 protected:
  ModelConfig config_;
};

std::shared_ptr<LatentModel> make_model(const ModelConfig& config);

// 0.5 * sum_j (mu_j^2 + sigma_j^2 - log sigma_j^2 - 1) over the last dimension.
at::Tensor kl_to_standard_normal(const at::Tensor& mu, const at::Tensor& log_sigma);

// Per-frame means over the batch: recon + beta * KL, KL = sum_t KL_t. With a capacity C > 0 the
// KL term is beta * |KL - C| instead (Burgess et al. 2018, "Understanding disentangling in
// beta-VAE"): a large beta then holds the latent's information near C nats rather than pressing
// it to 0, so the posterior cannot collapse onto the prior; C is raised over training.
struct LossTerms {
  at::Tensor loss, recon, kl;
};
LossTerms loss_terms(const ModelOutput& out, double beta, double capacity = 0);

}  // namespace langground::trainer
