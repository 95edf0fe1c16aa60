#include "trainer/dense_gemm.h"

#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include "tests/trainer/tensor_helpers.h"

namespace langground::trainer {
namespace {

using test::max_abs_diff;
using test::seeded_randn;

// Every layout the models pass (row-major, transposed views, one-row batches) against ATen.
TEST(DenseGemm, MatchesAtenForEveryLayout) {
  for (int64_t m : {1, 2, 5, 64}) {
    for (auto [k, n] : {std::pair<int64_t, int64_t>{7, 3}, {75, 48}, {562, 200}}) {
      const at::Tensor x = seeded_randn({m, k}, 1), w = seeded_randn({n, k}, 2), bias = seeded_randn({n}, 3);
      SCOPED_TRACE("m " + std::to_string(m) + " k " + std::to_string(k) + " n " + std::to_string(n));
      // The weight as a transposed view and as the [in, out] copy StepLinear keeps.
      EXPECT_LT(max_abs_diff(dense_linear(x, w.t(), bias), at::addmm(bias, x, w.t())), 1e-4);
      EXPECT_LT(max_abs_diff(dense_linear(x, w.t().contiguous(), bias), at::addmm(bias, x, w.t())), 1e-4);
      EXPECT_LT(max_abs_diff(dense_mm(x, w.t()), at::mm(x, w.t())), 1e-4);
      const at::Tensor g = seeded_randn({m, n}, 4);
      EXPECT_LT(max_abs_diff(dense_mm(g, w), at::mm(g, w)), 1e-4);
      EXPECT_LT(max_abs_diff(dense_mm(g.t(), x), at::mm(g.t(), x)), 1e-4);
      at::Tensor acc = seeded_randn({n, k}, 5), want = acc.clone();
      dense_mm_accumulate(acc, g.t(), x);
      want.addmm_(g.t(), x);
      EXPECT_LT(max_abs_diff(acc, want), 1e-4);
      // A one-row slice of a batch is the same row of the batch's product.
      if (m > 1) {
        EXPECT_LT(max_abs_diff(dense_linear(x.narrow(0, m - 1, 1), w.t(), bias),
                           dense_linear(x, w.t(), bias).narrow(0, m - 1, 1)), 1e-4);
      }
    }
  }
}

// The operands are read only, also where the product has one row and the bias broadcast to it
// is already contiguous (an aliasing trap), and in inference mode.
TEST(DenseGemm, LeavesItsInputsAlone) {
  const at::Tensor x = seeded_randn({1, 9}, 1), w = seeded_randn({4, 9}, 2), bias = seeded_randn({4}, 3);
  const at::Tensor x0 = x.clone(), w0 = w.clone(), b0 = bias.clone();
  c10::InferenceMode guard;
  for (int i = 0; i < 2; ++i) EXPECT_LT(max_abs_diff(dense_linear(x, w.t(), bias), at::addmm(b0, x0, w0.t())), 1e-5);
  EXPECT_TRUE(at::equal(x, x0));
  EXPECT_TRUE(at::equal(w, w0));
  EXPECT_TRUE(at::equal(bias, b0));
}

TEST(DenseGemm, OtherTypesAndStridesFallBackToAten) {
  const at::Tensor xd = seeded_randn({4, 6}, 1).to(at::kDouble), wd = seeded_randn({3, 6}, 2).to(at::kDouble);
  const at::Tensor bd = seeded_randn({3}, 3).to(at::kDouble);
  EXPECT_TRUE(at::allclose(dense_linear(xd, wd.t(), bd), at::addmm(bd, xd, wd.t())));
  const at::Tensor strided = seeded_randn({4, 12}, 4).slice(1, 0, 12, 2);  // no unit stride on either axis
  const at::Tensor w = seeded_randn({5, 6}, 5);
  EXPECT_LT(max_abs_diff(dense_mm(strided, w.t()), at::mm(strided, w.t())), 1e-5);
  EXPECT_THROW(dense_mm(seeded_randn({2, 3}, 6), seeded_randn({4, 2}, 7)), c10::Error);
}

}  // namespace
}  // namespace langground::trainer
