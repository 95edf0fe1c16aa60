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

// Every kernel test runs on both builds: the AVX2 + FMA one (where the CPU has it) and baseline
// x86-64.
class DrawPointwise : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override { use_baseline_pointwise_kernels(GetParam()); }
  void TearDown() override { use_baseline_pointwise_kernels(false); }
};
INSTANTIATE_TEST_SUITE_P(Builds, DrawPointwise, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("Baseline") : std::string("Avx2WhereAvailable");
                         });

TEST_P(DrawPointwise, ErrorImageMatchesTheSigmoidOverTheFloatRange) {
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

TEST_P(DrawPointwise, LstmCellMatchesTheFormula) {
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

TEST_P(DrawPointwise, FilterbankMatchesTheAutogradPath) {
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

// The kernel itself (no fallback to hide behind): a filter row per grid point, each summing to 1,
// with the shared parameters of an expanded row (stride 0, DRAW's first read) and a filter so
// narrow and far outside the image that only its edge pixel is left.
TEST_P(DrawPointwise, FilterbankKernelHandlesSharedRowsAndFarNarrowFilters) {
  const int64_t height = 36, width = 64, n = 5;
  const std::vector<float> shared = {0.1f, -0.2f, 0.3f, -0.5f, 0.2f};
  std::vector<float> fx(3 * n * width), fy(3 * n * height), gamma(3);
  gaussian_filterbank(shared.data(), /*raw_stride=*/0, 3, height, width, n, fx.data(), fy.data(), gamma.data());
  for (int64_t i = 1; i < 3; ++i) {
    for (int64_t j = 0; j < n * width; ++j) ASSERT_EQ(fx[i * n * width + j], fx[j]);
    EXPECT_EQ(gamma[i], gamma[0]);
  }
  auto row_sum = [](const float* row, int64_t size) {
    double t = 0;
    for (int64_t a = 0; a < size; ++a) t += row[a];
    return t;
  };
  for (int64_t r = 0; r < n; ++r) {
    EXPECT_NEAR(row_sum(fx.data() + r * width, width), 1.0, 1e-5) << "fx row " << r;
    EXPECT_NEAR(row_sum(fy.data() + r * height, height), 1.0, 1e-5) << "fy row " << r;
  }
  // gx~ = 20: centres ~650 px right of a 64 px image; sigma^2 = e^-10 makes k (63 - 650)^2 ~ 8e9.
  const std::vector<float> far = {20.0f, 0.0f, -10.0f, 0.0f, 0.0f};
  gaussian_filterbank(far.data(), 5, 1, height, width, n, fx.data(), fy.data(), gamma.data());
  for (int64_t r = 0; r < n; ++r) {
    EXPECT_EQ(fx[r * width + width - 1], 1.0f) << "row " << r << " rests on the last column";
    EXPECT_EQ(row_sum(fx.data() + r * width, width), 1.0) << "row " << r;
  }
}

TEST_P(DrawPointwise, EncodeMatchesTheAutogradPath) {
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

}  // namespace
}  // namespace langground::trainer
