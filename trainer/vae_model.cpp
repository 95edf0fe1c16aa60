#include "trainer/vae_model.h"

#include <torch/torch.h>

namespace langground::trainer {

VaeModel::VaeModel(const ModelConfig& c) : LatentModel(c) {
  TORCH_CHECK(c.height % 16 == 0 && c.width % 16 == 0,
              "the VAE needs frame sizes divisible by 16, got ", c.height, "x", c.width);
  namespace nn = torch::nn;
  feat_h_ = c.height / 16;
  feat_w_ = c.width / 16;
  auto conv = [](int64_t in, int64_t out) {
    return nn::Conv2d(nn::Conv2dOptions(in, out, 4).stride(2).padding(1));
  };
  auto deconv = [](int64_t in, int64_t out) {
    return nn::ConvTranspose2d(nn::ConvTranspose2dOptions(in, out, 4).stride(2).padding(1));
  };
  encoder_ = register_module(
      "encoder", nn::Sequential(conv(c.channels, 32), nn::ReLU(), conv(32, 64), nn::ReLU(),
                                conv(64, 128), nn::ReLU(), conv(128, 256), nn::ReLU()));
  const int64_t feat = 256 * feat_h_ * feat_w_;
  q_ = register_module("q", nn::Linear(feat, 2 * c.latent_dim()));
  expand_ = register_module("expand", nn::Linear(c.latent_dim(), feat));
  decoder_ = register_module(
      "decoder", nn::Sequential(nn::ReLU(), deconv(256, 128), nn::ReLU(), deconv(128, 64),
                                nn::ReLU(), deconv(64, 32), nn::ReLU(), deconv(32, c.channels)));
}

ModelOutput VaeModel::forward(const at::Tensor& x, c10::optional<at::Generator> gen,
                              bool keep_canvases) {
  const ModelConfig& c = config_;
  TORCH_CHECK(x.dim() == 4 && x.size(1) == c.channels && x.size(2) == c.height &&
                  x.size(3) == c.width,
              "the VAE expects frames [b, ", c.channels, ", ", c.height, ", ", c.width, "], got ",
              x.sizes());
  const auto q = q_->forward(encoder_->forward(x).flatten(1)).chunk(2, 1);
  const at::Tensor& mu = q[0];
  const at::Tensor& log_sigma = q[1];
  const at::Tensor z = mu + at::exp(log_sigma) * at::randn(mu.sizes(), gen, mu.options());
  const at::Tensor logits = decode(z);
  ModelOutput out;
  out.recon = at::binary_cross_entropy_with_logits(logits, x, {}, {}, at::Reduction::None)
                  .sum({1, 2, 3});
  out.kl = kl_to_standard_normal(mu, log_sigma).unsqueeze(1);
  out.mu = mu;
  if (keep_canvases) out.canvases.push_back(logits);
  return out;
}

at::Tensor VaeModel::encode_means(const at::Tensor& x) {
  return q_->forward(encoder_->forward(x).flatten(1)).chunk(2, 1)[0];
}

at::Tensor VaeModel::decode(const at::Tensor& z, std::vector<at::Tensor>* canvases) {
  TORCH_CHECK(z.dim() == 2 && z.size(1) == config_.latent_dim(), "VAE decode expects z [b, ",
              config_.latent_dim(), "], got ", z.sizes());
  at::Tensor logits =
      decoder_->forward(expand_->forward(z).view({z.size(0), 256, feat_h_, feat_w_}));
  if (canvases) canvases->push_back(logits);
  return logits;
}

}  // namespace langground::trainer
