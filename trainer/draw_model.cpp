#include "trainer/draw_model.h"

#include <cmath>

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include "trainer/draw_pointwise.h"
#include "trainer/filterbank.h"

namespace langground::trainer {

at::Tensor kl_to_standard_normal(const at::Tensor& mu, const at::Tensor& log_sigma) {
  return (0.5 * (mu * mu + at::exp(2 * log_sigma)) - log_sigma - 0.5).sum(-1);
}

LossTerms loss_terms(const ModelOutput& out, double beta, double capacity) {
  at::Tensor recon = out.recon.mean();
  at::Tensor kl = out.kl.sum(1).mean();
  if (capacity > 0) return {recon + beta * (kl - capacity).abs(), recon, kl};
  return {recon + beta * kl, recon, kl};
}

namespace {

// Whether a no-grad float pass can take the fused kernels of draw_pointwise.h.
bool fused_inference(const at::Tensor& t) {
  return !at::GradMode::is_enabled() && t.scalar_type() == at::kFloat && t.device().is_cpu();
}

// LSTM cell update from the pre-activations (gates i, f, g, o); updates c, returns h. On the fused
// path c's storage is overwritten in place (the states here are the loop's own).
at::Tensor lstm_update(const at::Tensor& gates, at::Tensor& c) {
  if (fused_inference(gates) && gates.is_contiguous() && c.scalar_type() == at::kFloat) {
    TORCH_CHECK(gates.dim() == 2 && c.dim() == 2 && gates.size(0) == c.size(0) && gates.size(1) == 4 * c.size(1),
                "lstm_update: gates ", gates.sizes(), " do not fit the cell state ", c.sizes());
    c = c.contiguous();  // a fresh state already is
    at::Tensor h = at::empty_like(c);
    lstm_cell_pointwise(gates.data_ptr<float>(), c.data_ptr<float>(), h.data_ptr<float>(), c.size(0),
                        c.size(1));
    return h;
  }
  const auto g = gates.chunk(4, 1);
  c = at::sigmoid(g[1]) * c + at::sigmoid(g[0]) * at::tanh(g[2]);
  return at::sigmoid(g[3]) * at::tanh(c);
}

// x - sigmoid(canvas): the part of the image the canvas does not yet explain.
at::Tensor canvas_error(const at::Tensor& x, const at::Tensor& canvas) {
  if (fused_inference(x) && x.is_contiguous() && canvas.is_contiguous() &&
      canvas.scalar_type() == at::kFloat && x.sizes() == canvas.sizes()) {
    at::Tensor out = at::empty_like(x);
    const float *px = x.data_ptr<float>(), *pc = canvas.data_ptr<float>();
    float* po = out.data_ptr<float>();
    at::parallel_for(0, x.numel(), 32768, [&](int64_t begin, int64_t end) {
      error_image(px + begin, pc + begin, po + begin, end - begin);
    });
    return out;
  }
  return x - at::sigmoid(canvas);
}

}  // namespace

DrawModel::DrawModel(const ModelConfig& c) : LatentModel(c) {
  const int64_t glimpse_size = c.channels * c.glimpse * c.glimpse;
  // The usual LSTM and linear initialisation ranges: 1/sqrt(hidden) and 1/sqrt(fan_in).
  enc_ = register_module("enc", std::make_shared<StepLinear>(2 * glimpse_size + c.dec_hidden + c.enc_hidden,
                                                            4 * c.enc_hidden, 1 / std::sqrt(double(c.enc_hidden))));
  dec_ = register_module("dec", std::make_shared<StepLinear>(c.z_per_step + c.dec_hidden, 4 * c.dec_hidden,
                                                            1 / std::sqrt(double(c.dec_hidden))));
  q_ = register_module("q", std::make_shared<StepLinear>(c.enc_hidden, 2 * c.z_per_step,
                                                        1 / std::sqrt(double(c.enc_hidden))));
  head_ = register_module("head", std::make_shared<StepLinear>(c.dec_hidden, 10 + glimpse_size,
                                                              1 / std::sqrt(double(c.dec_hidden))));
}

void DrawModel::finish_backward() {
  enc_->finish_backward();
  dec_->finish_backward();
  q_->finish_backward();
  head_->finish_backward();
}

ModelOutput DrawModel::run(const at::Tensor& x_chw, c10::optional<at::Generator> gen, bool sample,
                           bool keep_canvases) {
  const ModelConfig& c = config_;
  TORCH_CHECK(x_chw.dim() == 4 && x_chw.size(1) == c.channels && x_chw.size(2) == c.height &&
                  x_chw.size(3) == c.width,
              "DRAW expects frames [b, ", c.channels, ", ", c.height, ", ", c.width, "], got ",
              x_chw.sizes());
  const int64_t b = x_chw.size(0), n = c.glimpse;
  const at::Tensor x = chw_to_hcw(x_chw);  // [b, H, C, W]
  for (auto* layer : {enc_.get(), dec_.get(), q_.get(), head_.get()}) layer->begin(c.steps, b, x.options());
  at::Tensor canvas = at::zeros_like(x);
  at::Tensor h_dec = at::zeros({b, c.dec_hidden}, x.options());
  at::Tensor c_dec = at::zeros_like(h_dec);
  at::Tensor h_enc = at::zeros({b, c.enc_hidden}, x.options());
  at::Tensor c_enc = at::zeros_like(h_enc);
  // The first read comes from the zero decoder state: only the head's bias.
  at::Tensor read_raw = head_->bias.narrow(0, 5, 5).unsqueeze(0).expand({b, 5});

  const bool means_only = !sample && !keep_canvases && !at::GradMode::is_enabled();
  ModelOutput out;
  std::vector<at::Tensor> kls, mus;
  kls.reserve(c.steps);
  mus.reserve(c.steps);
  for (int64_t t = 0; t < c.steps; ++t) {
    const at::Tensor xhat = canvas_error(x, canvas);
    const Filterbank fr = make_filterbank(read_raw, c.height, c.width, n);
    const at::Tensor gx = read_glimpse(x, fr).reshape({b, -1});
    const at::Tensor gxhat = read_glimpse(xhat, fr).reshape({b, -1});
    h_enc = lstm_update(enc_->forward({gx, gxhat, h_dec, h_enc}, t), c_enc);
    const auto q = q_->forward({h_enc}, t).chunk(2, 1);
    const at::Tensor& mu = q[0];
    const at::Tensor& log_sigma = q[1];
    mus.push_back(mu);
    // The frozen encoder needs only the means: no KL, and no decoder pass after the last mean.
    if (means_only) {
      if (t + 1 == c.steps) break;
    } else {
      kls.push_back(kl_to_standard_normal(mu, log_sigma));
    }
    at::Tensor z = mu;
    if (sample) z = mu + at::exp(log_sigma) * at::randn(mu.sizes(), gen, mu.options());
    h_dec = lstm_update(dec_->forward({z, h_dec}, t), c_dec);
    const at::Tensor head = head_->forward({h_dec}, t);
    const Filterbank fw = make_filterbank(head.narrow(1, 0, 5), c.height, c.width, n);
    read_raw = head.narrow(1, 5, 5);
    canvas = canvas + write_patch(head.narrow(1, 10, head.size(1) - 10).reshape({b, n, c.channels, n}), fw);
    if (keep_canvases) out.canvases.push_back(hcw_to_chw(canvas));
  }
  if (sample || keep_canvases || at::GradMode::is_enabled())
    out.recon = at::binary_cross_entropy_with_logits(canvas, x, {}, {}, at::Reduction::None)
                    .sum({1, 2, 3});
  if (!means_only) out.kl = at::stack(kls, 1);
  out.mu = at::cat(mus, 1);
  return out;
}

ModelOutput DrawModel::forward(const at::Tensor& x, c10::optional<at::Generator> gen,
                               bool keep_canvases) {
  return run(x, gen, /*sample=*/true, keep_canvases);
}

at::Tensor DrawModel::encode_means(const at::Tensor& x) {
  return run(x, c10::nullopt, /*sample=*/false, false).mu;
}

at::Tensor DrawModel::decode(const at::Tensor& z, std::vector<at::Tensor>* canvases) {
  const ModelConfig& c = config_;
  TORCH_CHECK(z.dim() == 2 && z.size(1) == c.latent_dim(), "DRAW decode expects z [b, ",
              c.latent_dim(), "], got ", z.sizes());
  const int64_t b = z.size(0), n = c.glimpse;
  for (auto* layer : {dec_.get(), head_.get()}) layer->begin(c.steps, b, z.options());
  at::Tensor canvas = at::zeros({b, c.height, c.channels, c.width}, z.options());
  at::Tensor h_dec = at::zeros({b, c.dec_hidden}, z.options());
  at::Tensor c_dec = at::zeros_like(h_dec);
  for (int64_t t = 0; t < c.steps; ++t) {
    h_dec = lstm_update(dec_->forward({z.narrow(1, t * c.z_per_step, c.z_per_step), h_dec}, t), c_dec);
    const at::Tensor head = head_->forward({h_dec}, t);
    const Filterbank fw = make_filterbank(head.narrow(1, 0, 5), c.height, c.width, n);
    canvas = canvas + write_patch(head.narrow(1, 10, head.size(1) - 10).reshape({b, n, c.channels, n}), fw);
    if (canvases) canvases->push_back(hcw_to_chw(canvas));
  }
  return hcw_to_chw(canvas);
}

}  // namespace langground::trainer
