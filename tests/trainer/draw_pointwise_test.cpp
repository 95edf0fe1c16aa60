// The fused inference kernels against the formulas they replace (double-precision references)
// and against the ATen path the training pass keeps.
#include "trainer/draw_pointwise.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tests/trainer/tensor_helpers.h"
#include "tests/trainer/tiny_model.h"
#include "trainer/draw_model.h"
#include "trainer/filterbank.h"

namespace langground::trainer {
namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

TEST(DrawPointwise, ErrorImageMatchesTheSigmoidOverTheFloatRange) {
  // 20,001 points (not a multiple of the 8 lanes, so the tail runs too) across and past the
  // range where the exponential saturates.
  std::vector<float> canvas, x;
  for (int i = -10000; i <= 10000; ++i) {
    canvas.push_back(float(i) * 0.012f);
    x.push_back(float(i % 7) * 0.1f);
  }
  std::vector<float> out(canvas.size(), -7.0f);
  error_image(x.data(), canvas.data(), out.data(), int64_t(out.size()));
  double worst = 0;
  for (size_t i = 0; i < out.size(); ++i)
    worst = std::max(worst, std::abs(double(out[i]) - (double(x[i]) - sigmoid(canvas[i]))));
  EXPECT_LT(worst, 3e-7) << "absolute error of x - sigmoid(canvas)";
  // With x = 0 the output is the sigmoid itself: its relative error down to sigmoid(-87) ~ 1e-38
  // (below that the kernel's exp saturates and returns ~1e-38 for what is smaller still).
  const std::vector<float> zeros(canvas.size(), 0.0f);
  error_image(zeros.data(), canvas.data(), out.data(), int64_t(out.size()));
  double worst_relative = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (canvas[i] < -87.0f) {
      EXPECT_LE(-out[i], 1e-37f) << "saturated at canvas " << canvas[i];
      continue;
    }
    const double s = sigmoid(canvas[i]);
    worst_relative = std::max(worst_relative, std::abs(-double(out[i]) - s) / s);
  }
  EXPECT_LT(worst_relative, 1e-6) << "relative error of the sigmoid";
}

TEST(DrawPointwise, LstmCellMatchesTheFormula) {
  const int64_t rows = 3, hidden = 37;  // 37: four full lanes and a tail
  const at::Tensor gates = test::seeded_randn({rows, 4 * hidden}, 1) * 4;
  const at::Tensor c0 = test::seeded_randn({rows, hidden}, 2) * 2;
  at::Tensor c = c0.clone(), h = at::full({rows, hidden}, 9.0f);
  lstm_cell_pointwise(gates.data_ptr<float>(), c.data_ptr<float>(), h.data_ptr<float>(), rows, hidden);
  const auto g = gates.to(at::kDouble).chunk(4, 1);
  const at::Tensor c_ref = at::sigmoid(g[1]) * c0.to(at::kDouble) + at::sigmoid(g[0]) * at::tanh(g[2]);
  const at::Tensor h_ref = at::sigmoid(g[3]) * at::tanh(c_ref);
  EXPECT_LT(test::max_abs_diff(c.to(at::kDouble), c_ref), 1e-6);
  EXPECT_LT(test::max_abs_diff(h.to(at::kDouble), h_ref), 1e-6);
}

TEST(DrawPointwise, FilterbankMatchesTheAutogradPath) {
  // Ordinary parameters, plus filters centred far outside the image and very narrow or wide ones.
  at::Tensor raw = test::seeded_randn({8, 5}, 3) * 1.5;
  raw[5] = torch::tensor({40.0f, -40.0f, -6.0f, 0.0f, 0.5f});
  raw[6] = torch::tensor({0.1f, 0.2f, 5.0f, 2.0f, -0.5f});
  raw[7] = torch::tensor({-0.9f, 0.9f, -12.0f, -3.0f, 0.0f});
  const int64_t height = 12, width = 21, n = 5;
  Filterbank fused;
  {
    torch::NoGradGuard no_grad;
    fused = make_filterbank(raw, height, width, n);
  }
  const at::Tensor raw_ref = raw.to(at::kDouble).requires_grad_(true);
  const Filterbank ref = make_filterbank(raw_ref, height, width, n);  // the ATen ops, in double
  // Float rounding of a filter's centre (~1e-6 px at 20 px) moves a narrow Gaussian's values by
  // up to ~1e-5: the float ATen path differs from double by as much.
  EXPECT_LT(test::max_abs_diff(fused.fx.to(at::kDouble), ref.fx.detach()), 1e-5);
  EXPECT_LT(test::max_abs_diff(fused.fy.to(at::kDouble), ref.fy.detach()), 1e-5);
  EXPECT_LT(test::max_abs_diff(fused.gamma.to(at::kDouble), ref.gamma.detach()), 1e-6);
  EXPECT_TRUE(at::allclose(fused.fx.sum(-1), at::ones({8, n}), 1e-5, 1e-5));
  // A column slice of a wider tensor (the decoder head's output) reads the same.
  const at::Tensor wide = at::cat({at::zeros({8, 3}), raw, at::zeros({8, 2})}, 1);
  torch::NoGradGuard no_grad;
  const Filterbank sliced = make_filterbank(wide.narrow(1, 3, 5), height, width, n);
  EXPECT_TRUE(at::equal(sliced.fx, fused.fx));
  EXPECT_TRUE(at::equal(sliced.fy, fused.fy));
}

TEST(DrawPointwise, EncodeMatchesTheAutogradPath) {
  torch::manual_seed(0);
  ModelConfig config = testing::tiny_config();
  config.height = 12;
  config.width = 19;
  config.enc_hidden = 21;  // lanes plus a tail
  DrawModel model(config);
  const at::Tensor x = at::rand({4, 3, 12, 19}, at::make_generator<at::CPUGeneratorImpl>(5));
  const at::Tensor reference = model.encode_means(x);  // grad mode: the ATen ops
  ASSERT_TRUE(reference.requires_grad());
  at::Tensor fused;
  {
    c10::InferenceMode guard;
    fused = model.encode_means(x);
  }
  EXPECT_EQ(fused.sizes(), reference.sizes());
  EXPECT_LT(test::max_abs_diff(fused, reference.detach()), 1e-5);
}

// The float training pass (oneDNN's float GEMMs, the filterbank's float kernels) against the same
// model in double (BLAS dgemm): the means' gradients with respect to every parameter agree to
// float precision, so the float path's speed-ups change rounding only.
TEST(DrawPointwise, FloatTrainingGradientsMatchDouble) {
  const ModelConfig config = testing::tiny_config();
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

}  // namespace
}  // namespace langground::trainer
