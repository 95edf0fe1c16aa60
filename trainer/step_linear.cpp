#include "trainer/step_linear.h"

#include <ATen/ATen.h>
#include <torch/autograd.h>

#include "trainer/dense_gemm.h"

namespace langground::trainer {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

struct StepLinearFn : torch::autograd::Function<StepLinearFn> {
  static at::Tensor forward(AutogradContext* ctx, at::TensorList pieces, StepLinear* layer,
                            int64_t step) {
    at::Tensor x = layer->inputs_[step];
    at::cat_out(x, pieces, 1);
    std::vector<int64_t> widths;
    for (const at::Tensor& p : pieces) widths.push_back(p.size(1));
    ctx->saved_data["step"] = step;
    ctx->saved_data["widths"] = widths;
    ctx->saved_data["layer"] = int64_t(reinterpret_cast<intptr_t>(layer));
    return layer->linear(x);
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    auto* layer = reinterpret_cast<StepLinear*>(intptr_t(ctx->saved_data["layer"].toInt()));
    const int64_t step = ctx->saved_data["step"].toInt();
    const auto widths = ctx->saved_data["widths"].toIntVector();
    const at::Tensor g = grads[0];
    layer->grads_[step].copy_(g);
    layer->recorded_[size_t(step)] = true;
    const at::Tensor gx = dense_mm(g, layer->weight);
    variable_list out;
    int64_t offset = 0;
    for (int64_t w : widths) {
      out.push_back(gx.narrow(1, offset, w));
      offset += w;
    }
    out.emplace_back();  // layer
    out.emplace_back();  // step
    return out;
  }
};

}  // namespace

StepLinear::StepLinear(int64_t in, int64_t out, double bound) : in_(in), out_(out) {
  weight = register_parameter("weight", at::empty({out, in}).uniform_(-bound, bound));
  bias = register_parameter("bias", at::empty({out}).uniform_(-bound, bound));
}

at::Tensor StepLinear::linear(const at::Tensor& x) {
  return dense_linear(x, weight_copy_is_faster(x.size(0), out_) ? weight_in_out() : weight.t(), bias);
}

at::Tensor StepLinear::weight_in_out() {
  std::lock_guard<std::mutex> lock(weight_t_mu_);
  const uint32_t version = weight._version();
  if (!weight_t_.defined() || weight_t_source_ != weight.data_ptr() || weight_t_version_ != version ||
      weight_t_.scalar_type() != weight.scalar_type()) {
    // A plain tensor even when first asked for inside InferenceMode, so later grad-mode passes
    // may use it too.
    c10::InferenceMode normal_tensors(false);
    at::NoGradGuard no_grad;
    weight_t_ = weight.detach().t().contiguous();
    weight_t_source_ = weight.data_ptr();
    weight_t_version_ = version;
  }
  return weight_t_;
}

void StepLinear::begin(int64_t steps, int64_t batch, const at::TensorOptions& options) {
  if (!at::GradMode::is_enabled()) return;
  inputs_ = at::empty({steps, batch, in_}, options);
  grads_ = at::empty({steps, batch, out_}, options);
  recorded_.assign(size_t(steps), false);
}

at::Tensor StepLinear::forward(const std::vector<at::Tensor>& pieces, int64_t step) {
  if (!at::GradMode::is_enabled()) return linear(at::cat(pieces, 1));
  if (!weight.requires_grad()) return at::addmm(bias, at::cat(pieces, 1), weight.t());  // autograd to the inputs
  TORCH_CHECK(inputs_.defined() && step < inputs_.size(0) && pieces.at(0).size(0) == inputs_.size(1),
              "StepLinear: begin() was not called for this pass");
  return StepLinearFn::apply(at::TensorList(pieces), this, step);
}

void StepLinear::finish_backward() {
  if (!inputs_.defined()) return;
  // Steps whose output never reached the loss have no gradient; leave them out.
  int64_t n = 0;
  while (n < int64_t(recorded_.size()) && recorded_[size_t(n)]) ++n;
  for (size_t t = size_t(n); t < recorded_.size(); ++t)
    TORCH_CHECK(!recorded_[t], "StepLinear: gradients recorded for a non-contiguous set of steps");
  if (n > 0) {
    const at::Tensor x = inputs_.narrow(0, 0, n).reshape({-1, in_});
    const at::Tensor g = grads_.narrow(0, 0, n).reshape({-1, out_});
    at::NoGradGuard no_grad;
    // The bias may already hold an autograd contribution (DRAW's first read uses it directly).
    if (weight.grad().defined()) dense_mm_accumulate(weight.mutable_grad(), g.t(), x);
    else weight.mutable_grad() = dense_mm(g.t(), x);
    if (bias.grad().defined()) bias.mutable_grad().add_(g.sum(0));
    else bias.mutable_grad() = g.sum(0);
  }
  inputs_ = at::Tensor();
  grads_ = at::Tensor();
  recorded_.clear();
}

}  // namespace langground::trainer
