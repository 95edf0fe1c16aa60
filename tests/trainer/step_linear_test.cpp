#include "trainer/step_linear.h"

#include <sstream>

#include <ATen/ATen.h>
#include <gtest/gtest.h>
#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include "tests/trainer/tensor_helpers.h"

namespace langground::trainer {
namespace {

using test::max_abs_diff;
using test::seeded_randn;

// What the layer must compute, straight from its current parameters.
at::Tensor reference(const StepLinear& l, const at::Tensor& x) { return at::addmm(l.bias, x, l.weight.t()); }

// Both weight layouts (the parameter or its cached transpose, chosen by rows, width and CPU:
// weight_copy_is_faster) give x W^T + b, for a narrow and a wide layer.
TEST(StepLinear, EveryBatchSizeMatchesTheLinearMap) {
  at::NoGradGuard no_grad;
  for (int64_t out : {21, 1100}) {
    StepLinear l(37, out, 0.3);
    for (int64_t b : {1, 2, 3, 4, 16, 32, 64}) {
      const at::Tensor x = seeded_randn({b, 37}, uint64_t(b));
      EXPECT_LT(max_abs_diff(l.linear(x), reference(l, x)), 1e-5) << "batch " << b << ", out " << out;
    }
  }
}

// The cached [in, out] copy must never serve a stale weight: optimizer steps, in-place edits
// and checkpoint loads all change the weight without replacing the tensor.
TEST(StepLinear, CachedTransposeFollowsEveryWeightUpdate) {
  auto layer = std::make_shared<StepLinear>(12, 9, 0.3);
  StepLinear& l = *layer;
  const at::Tensor x = seeded_randn({8, 12}, 1);
  auto check = [&](const char* after) {
    at::NoGradGuard no_grad;
    EXPECT_LT(max_abs_diff(l.linear(x), reference(l, x)), 1e-5) << "after " << after;
  };
  check("construction");

  torch::optim::Adam adam(l.parameters(), torch::optim::AdamOptions(0.1));
  // StepLinear's autograd node hangs off its inputs (in DRAW they always carry a gradient).
  const at::Tensor x_grad = x.clone().requires_grad_(true);
  for (int i = 0; i < 2; ++i) {
    adam.zero_grad();
    l.begin(1, 8, x.options());
    l.forward({x_grad}, 0).pow(2).sum().backward();
    l.finish_backward();
    adam.step();
    check("an Adam step");
  }
  {
    at::NoGradGuard no_grad;
    l.weight.mul_(-2);
  }
  check("an in-place edit");

  auto other = std::make_shared<StepLinear>(12, 9, 0.3);
  {
    at::NoGradGuard no_grad;
    other->weight.uniform_(-5, 5);
  }
  std::stringstream buffer;
  torch::save(other, buffer);
  torch::load(layer, buffer);
  check("a checkpoint load");
  EXPECT_TRUE(at::equal(l.weight, other->weight));

  {
    c10::InferenceMode inference;  // a frozen encoder's first call
    l.weight_in_out();
  }
  check("a first use in inference mode");
}

}  // namespace
}  // namespace langground::trainer
