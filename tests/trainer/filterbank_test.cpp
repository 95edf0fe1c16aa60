#include "trainer/filterbank.h"

#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace langground::trainer {
namespace {

at::Tensor raw_params(double gx, double gy, double log_sigma2, double log_delta, double log_gamma,
                      at::ScalarType type = at::kDouble) {
  return torch::tensor({gx, gy, log_sigma2, log_delta, log_gamma}, type).view({1, 5});
}

// The reference: plain einsum, no custom kernels.
at::Tensor reference_read(const at::Tensor& x, const Filterbank& f) {
  return at::einsum("bnh,bhcw,bmw->bncm", {f.fy, x, f.fx}) * f.gamma.view({-1, 1, 1, 1});
}
at::Tensor reference_write(const at::Tensor& p, const Filterbank& f) {
  return at::einsum("bnh,bncm,bmw->bhcw", {f.fy, p, f.fx}) / f.gamma.view({-1, 1, 1, 1});
}

TEST(Filterbank, RowsSumToOne) {
  torch::manual_seed(1);
  const at::Tensor raw = torch::randn({6, 5}, torch::kDouble) * 2;
  const Filterbank f = make_filterbank(raw, /*height=*/12, /*width=*/20, /*n=*/5);
  ASSERT_EQ(f.fx.sizes(), (std::vector<int64_t>{6, 5, 20}));
  ASSERT_EQ(f.fy.sizes(), (std::vector<int64_t>{6, 5, 12}));
  EXPECT_TRUE(at::allclose(f.fx.sum(-1), at::ones({6, 5}, at::kDouble), 1e-12, 1e-12));
  EXPECT_TRUE(at::allclose(f.fy.sum(-1), at::ones({6, 5}, at::kDouble), 1e-12, 1e-12));
  EXPECT_TRUE((f.fx >= 0).all().item<bool>());
}

TEST(Filterbank, CentredGridAndStride) {
  // gx~ = gy~ = 0 centres the grid; delta~ = 1 spreads N filters over the whole image.
  const Filterbank f = make_filterbank(raw_params(0, 0, std::log(0.01), 0, 0), 9, 9, 9);
  const at::Tensor peak = f.fx[0].argmax(1);
  for (int64_t i = 0; i < 9; ++i) EXPECT_EQ(peak[i].item<int64_t>(), i) << "filter " << i;
}

TEST(Filterbank, CentredFullStrideReadReproducesTheImage) {
  torch::manual_seed(2);
  const int64_t h = 8, w = 8;
  const at::Tensor img = torch::rand({1, h, 3, w}, torch::kDouble);
  // Narrow filters: the read is the image, up to a blur of weight exp(-1 / (2 sigma^2)).
  const Filterbank sharp = make_filterbank(raw_params(0, 0, std::log(0.05), 0, 0), h, w, h);
  EXPECT_LT((read_glimpse(img, sharp) - img).abs().max().item<double>(), 1e-3);
  // Wider filters blur: still close to the image on average, but no longer equal.
  const Filterbank blurry = make_filterbank(raw_params(0, 0, std::log(0.5), 0, 0), h, w, h);
  const double err = (read_glimpse(img, blurry) - img).abs().mean().item<double>();
  EXPECT_GT(err, 1e-3);
  EXPECT_LT(err, (img - img.mean()).abs().mean().item<double>());
  // gamma scales the glimpse.
  const Filterbank bright = make_filterbank(raw_params(0, 0, std::log(0.05), 0, std::log(2.0)), h, w, h);
  EXPECT_TRUE(at::allclose(read_glimpse(img, bright), 2 * read_glimpse(img, sharp)));
}

TEST(Filterbank, WriteThenReadIsConsistent) {
  torch::manual_seed(3);
  // With the identity-like grid, writing a patch paints it and reading gives it back.
  const int64_t s = 6;
  const at::Tensor patch = torch::rand({1, s, 3, s}, torch::kDouble);
  const Filterbank id = make_filterbank(raw_params(0, 0, std::log(0.04), 0, 0), s, s, s);
  const at::Tensor canvas = write_patch(patch, id);
  EXPECT_LT((canvas - patch).abs().max().item<double>(), 1e-3);
  EXPECT_LT((read_glimpse(canvas, id) - patch).abs().max().item<double>(), 2e-3);
  // In general read(write(P)) = (F_Y F_Y^T) P (F_X F_X^T), gamma cancelling.
  const at::Tensor raw = torch::randn({4, 5}, torch::kDouble) * 0.5;
  const Filterbank f = make_filterbank(raw, 10, 7, 4);
  const at::Tensor p = torch::randn({4, 4, 3, 4}, torch::kDouble);
  const at::Tensor a = at::bmm(f.fy, f.fy.transpose(1, 2));
  const at::Tensor b = at::bmm(f.fx, f.fx.transpose(1, 2));
  const at::Tensor expected = at::einsum("bnk,bkcl,bml->bncm", {a, p, b});
  EXPECT_TRUE(at::allclose(read_glimpse(write_patch(p, f), f), expected, 1e-10, 1e-12));
}

// The custom batched kernels agree with einsum, forward and backward, in float and double.
void check_kernels_match(at::ScalarType type, double tol) {
  torch::manual_seed(4);
  const int64_t b = 5, h = 9, w = 11, c = 3, n = 4;
  const auto opts = torch::TensorOptions().dtype(type);
  for (bool write : {false, true}) {
    const at::Tensor raw = (torch::randn({b, 5}, opts) * 0.5).requires_grad_();
    const at::Tensor in = (write ? torch::randn({b, n, c, n}, opts) : torch::rand({b, h, c, w}, opts))
                              .requires_grad_();
    const Filterbank f = make_filterbank(raw, h, w, n);
    const at::Tensor out = write ? write_patch(in, f) : read_glimpse(in, f);
    const at::Tensor ref = write ? reference_write(in, f) : reference_read(in, f);
    ASSERT_EQ(out.sizes(), ref.sizes());
    EXPECT_TRUE(at::allclose(out, ref, tol, tol)) << (write ? "write" : "read");
    const at::Tensor up = torch::randn(out.sizes(), opts);
    const auto g = torch::autograd::grad({(out * up).sum()}, {raw, in}, {}, /*retain_graph=*/true);
    const auto gr = torch::autograd::grad({(ref * up).sum()}, {raw, in});
    EXPECT_TRUE(at::allclose(g[0], gr[0], tol, tol)) << (write ? "write" : "read") << " d raw";
    EXPECT_TRUE(at::allclose(g[1], gr[1], tol, tol)) << (write ? "write" : "read") << " d input";
  }
}
TEST(Filterbank, KernelsMatchEinsumDouble) { check_kernels_match(at::kDouble, 1e-10); }
TEST(Filterbank, KernelsMatchEinsumFloat) { check_kernels_match(at::kFloat, 1e-4); }

TEST(Filterbank, GradientsReachAllFiveParametersFiniteDifference) {
  torch::manual_seed(5);
  const int64_t b = 2, h = 6, w = 7, n = 3;
  const at::Tensor x = torch::rand({b, h, 3, w}, torch::kDouble);
  const at::Tensor p = torch::randn({b, n, 3, n}, torch::kDouble);
  const at::Tensor r1 = torch::randn({b, n, 3, n}, torch::kDouble);
  const at::Tensor r2 = torch::randn({b, h, 3, w}, torch::kDouble);
  auto loss = [&](const at::Tensor& read_raw, const at::Tensor& write_raw) {
    const Filterbank fr = make_filterbank(read_raw, h, w, n);
    const Filterbank fw = make_filterbank(write_raw, h, w, n);
    return (read_glimpse(x, fr) * r1).sum() + (write_patch(p, fw) * r2).sum();
  };
  const at::Tensor read_raw = (torch::randn({b, 5}, torch::kDouble) * 0.3).requires_grad_();
  const at::Tensor write_raw = (torch::randn({b, 5}, torch::kDouble) * 0.3).requires_grad_();
  const auto grads = torch::autograd::grad({loss(read_raw, write_raw)}, {read_raw, write_raw});
  const double eps = 1e-6;
  for (int which = 0; which < 2; ++which) {
    for (int64_t i = 0; i < b; ++i) {
      for (int64_t k = 0; k < 5; ++k) {
        at::Tensor plus_r = read_raw.detach().clone(), minus_r = plus_r.clone();
        at::Tensor plus_w = write_raw.detach().clone(), minus_w = plus_w.clone();
        (which == 0 ? plus_r : plus_w)[i][k] += eps;
        (which == 0 ? minus_r : minus_w)[i][k] -= eps;
        const double fd = (loss(plus_r, plus_w).item<double>() - loss(minus_r, minus_w).item<double>()) / (2 * eps);
        const double an = grads[size_t(which)][i][k].item<double>();
        EXPECT_NEAR(an, fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << (which == 0 ? "read" : "write") << " image " << i << " parameter " << k;
        EXPECT_GT(std::abs(an), 1e-8) << "no gradient reaches parameter " << k;
      }
    }
  }
}

TEST(Filterbank, FarOutsideTheImageStaysFiniteAndNormalised) {
  for (at::ScalarType type : {at::kFloat, at::kDouble}) {
    const Filterbank f = make_filterbank(raw_params(50, -50, std::log(0.01), 0, 0, type), 8, 8, 4);
    EXPECT_TRUE(at::isfinite(f.fx).all().item<bool>());
    EXPECT_TRUE(at::isfinite(f.fy).all().item<bool>());
    EXPECT_TRUE(at::allclose(f.fx.sum(-1), at::ones({1, 4}, type)));
    // Far right of the image: the filters rest on the last column; far above: on the first row.
    EXPECT_NEAR(f.fx[0][0][7].item<double>(), 1.0, 1e-6);
    EXPECT_NEAR(f.fy[0][0][0].item<double>(), 1.0, 1e-6);
  }
}

}  // namespace
}  // namespace langground::trainer
