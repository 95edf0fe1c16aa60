#include "trainer/draw_model.h"

#include <cmath>

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tests/trainer/tensor_helpers.h"
#include "tests/trainer/tiny_model.h"
#include "trainer/vae_model.h"

namespace langground::trainer {
namespace {
using testing::tiny_config;

at::Tensor synthetic_batch(int b, at::ScalarType type = at::kFloat) {
  std::vector<at::Tensor> frames;
  for (int k = 0; k < b; ++k) {
    auto f = testing::synthetic_frame(k);
    frames.push_back(torch::from_blob(f.data(), {3, 16, 16}, at::kByte).clone());
  }
  return at::stack(frames).to(type) / 255;
}

TEST(Kl, MatchesTheClosedForm) {
  // KL(N(mu, s^2) || N(0, 1)) = 0.5 (mu^2 + s^2 - log s^2 - 1) per dimension.
  const at::Tensor mu = torch::tensor({{0.0, 1.0, -2.0}}, at::kDouble);
  const at::Tensor log_sigma = torch::tensor({{0.0, 0.0, std::log(0.5)}}, at::kDouble);
  const double expected = 0 + 0.5 + 0.5 * (4 + 0.25 - std::log(0.25) - 1);
  EXPECT_NEAR(kl_to_standard_normal(mu, log_sigma).item<double>(), expected, 1e-12);
  // And agrees with a Monte Carlo estimate of E_q[log q(z) - log p(z)].
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(9);
  const at::Tensor eps = at::randn({400000, 3}, gen, at::TensorOptions(at::kDouble));
  const at::Tensor s = at::exp(log_sigma);
  const at::Tensor z = mu + s * eps;
  const at::Tensor log_q = (-0.5 * eps * eps - at::log(s)).sum(1);
  const at::Tensor log_p = (-0.5 * z * z).sum(1);
  EXPECT_NEAR((log_q - log_p).mean().item<double>(), expected, 0.02);
}

TEST(DrawModel, ShapesAndParameterCountOfThePaperConfiguration) {
  DrawModel m{ModelConfig{}};
  int64_t params = 0;
  for (const auto& p : m.parameters()) params += p.numel();
  // Encoder LSTM over [2 x 3 x 15 x 15 glimpses, h_dec, h_enc], decoder LSTM over [z, h_dec],
  // the posterior layer and the fused attention/patch head.
  const int64_t expected = (1350 + 512 + 512 + 1) * 2048 + (50 + 512 + 1) * 2048 + (512 + 1) * 100 +
                           (512 + 1) * 685;
  EXPECT_EQ(params, expected);
  EXPECT_NEAR(params / 1e6, 6.42, 0.01);
  EXPECT_EQ(m.config().latent_dim(), 500);
}

TEST(DrawModel, ForwardEncodeDecode) {
  torch::manual_seed(0);
  DrawModel m(tiny_config());
  const at::Tensor x = synthetic_batch(5);
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const ModelOutput out = m.forward(x, gen, /*keep_canvases=*/true);
  EXPECT_EQ(out.recon.sizes(), (std::vector<int64_t>{5}));
  EXPECT_EQ(out.kl.sizes(), (std::vector<int64_t>{5, 3}));
  EXPECT_EQ(out.mu.sizes(), (std::vector<int64_t>{5, 12}));
  ASSERT_EQ(out.canvases.size(), 3u);
  EXPECT_EQ(out.canvases[0].sizes(), x.sizes());
  EXPECT_TRUE((out.kl >= 0).all().item<bool>());
  c10::InferenceMode guard;
  const at::Tensor mu1 = m.encode_means(x), mu2 = m.encode_means(x);
  EXPECT_TRUE(at::equal(mu1, mu2));  // deterministic
  // Encoding a frame alone gives the same means as in a batch.
  EXPECT_TRUE(at::allclose(m.encode_means(x.narrow(0, 2, 1)), mu1.narrow(0, 2, 1), 1e-5, 1e-6));
  std::vector<at::Tensor> canvases;
  const at::Tensor logits = m.decode(mu1, &canvases);
  EXPECT_EQ(logits.sizes(), x.sizes());
  EXPECT_EQ(canvases.size(), 3u);
  EXPECT_THROW(m.encode_means(at::zeros({1, 3, 8, 8})), c10::Error);
}

// The whole model's gradient (custom attention kernels and per-pass weight gradients included)
// against central finite differences, in double precision.
TEST(DrawModel, GradientsMatchFiniteDifferences) {
  torch::manual_seed(3);
  DrawModel m(tiny_config());
  m.to(at::kDouble);
  const at::Tensor x = synthetic_batch(3, at::kDouble);
  auto loss = [&] {
    at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(7);
    return loss_terms(m.forward(x, gen), /*beta=*/2.0).loss;
  };
  m.zero_grad();
  loss().backward();
  m.finish_backward();
  const double eps = 1e-6;
  int checked = 0;
  for (const auto& item : m.named_parameters()) {
    at::Tensor p = item.value();
    ASSERT_TRUE(p.grad().defined()) << item.key();
    for (int64_t idx : {int64_t(0), p.numel() / 2, p.numel() - 1}) {
      at::Tensor flat = p.detach().view(-1);
      const double old = flat[idx].item<double>();
      double up, down;
      {
        torch::NoGradGuard g;
        flat[idx] = old + eps;
        up = loss().item<double>();
        flat[idx] = old - eps;
        down = loss().item<double>();
        flat[idx] = old;
      }
      const double fd = (up - down) / (2 * eps);
      const double an = p.grad().view(-1)[idx].item<double>();
      EXPECT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd))) << item.key() << "[" << idx << "]";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8 * 3);  // weight and bias of enc, dec, q, head
}

// The float training pass (oneDNN's float GEMMs, the filterbank's float kernels) against the same
// model in double (BLAS dgemm): the means' gradients with respect to every parameter agree to
// float precision, so the float path's speed-ups change rounding only.
TEST(DrawModel, FloatTrainingGradientsMatchDouble) {
  const ModelConfig config = tiny_config();
  const at::Tensor x = at::rand({3, 3, 16, 16}, at::make_generator<at::CPUGeneratorImpl>(6));
  const at::Tensor weights = test::seeded_randn({3, config.latent_dim()}, 7);
  auto gradients = [&](at::ScalarType type) {
    torch::manual_seed(0);  // the same initial weights for both models
    DrawModel model(config);
    model.to(type);
    (model.encode_means(x.to(type)) * weights.to(type)).sum().backward();
    model.finish_backward();
    std::vector<at::Tensor> g;
    for (const auto& p : model.parameters()) g.push_back(p.grad().to(at::kDouble));
    return g;
  };
  const std::vector<at::Tensor> in_float = gradients(at::kFloat);
  const std::vector<at::Tensor> in_double = gradients(at::kDouble);
  ASSERT_EQ(in_float.size(), in_double.size());
  for (size_t i = 0; i < in_float.size(); ++i) {
    const double scale = in_double[i].abs().max().item<double>();
    EXPECT_LT(test::max_abs_diff(in_float[i], in_double[i]), 1e-4 * scale + 1e-7) << "parameter " << i;
  }
}

TEST(VaeModel, ShapesAndLatentBudget) {
  torch::manual_seed(0);
  VaeModel paper{ModelConfig{"vae"}};
  EXPECT_EQ(paper.config().latent_dim(), 500);
  VaeModel m(tiny_config("vae"));
  const at::Tensor x = synthetic_batch(4);
  at::Generator gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const ModelOutput out = m.forward(x, gen);
  EXPECT_EQ(out.recon.sizes(), (std::vector<int64_t>{4}));
  EXPECT_EQ(out.kl.sizes(), (std::vector<int64_t>{4, 1}));
  EXPECT_EQ(out.mu.sizes(), (std::vector<int64_t>{4, 12}));
  EXPECT_EQ(m.decode(out.mu).sizes(), x.sizes());
  EXPECT_THROW(VaeModel(ModelConfig{"vae", 3, 20, 20}), c10::Error);
}

}  // namespace
}  // namespace langground::trainer
