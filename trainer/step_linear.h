// A linear layer applied at every step of an unrolled recurrence (DRAW's LSTMs and heads), with
// its weight gradient formed once per backward pass instead of once per step.
//
// With plain autograd, a weight used at T steps gets T separate GEMMs of K = batch each, and a
// full-size gradient tensor is allocated and summed into the accumulator at every step (for the
// encoder LSTM, 19 MB ten times per batch). Here the backward of each step returns only the
// input gradient and records the output gradient; finish_backward() then computes
// dW = G^T X and db = sum G with one GEMM over all steps (K = T * batch). The inputs are
// concatenated into a per-pass buffer as they arrive, so no separate concatenation is needed.
//
// Contract: call begin(steps, batch, options) before a pass, forward(pieces, t) at step t, and
// finish_backward() after loss.backward(); without finish_backward() the weights get no gradient.
// Outside grad mode it is a plain linear layer.
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include <torch/nn/module.h>

namespace langground::trainer {

class StepLinear : public torch::nn::Module {
 public:
  StepLinear(int64_t in, int64_t out, double init_bound);
  void begin(int64_t steps, int64_t batch, const at::TensorOptions& options);
  // pieces are concatenated along dim 1 (their widths must sum to `in`).
  at::Tensor forward(const std::vector<at::Tensor>& pieces, int64_t step);
  void finish_backward();
  // x [b, in] -> x W^T + bias with the weight in the layout oneDNN runs fastest for this b and
  // this CPU: a cached [in, out] copy or the [out, in] parameter itself (weight_copy_is_faster).
  at::Tensor linear(const at::Tensor& x);
  // weight^T as a contiguous [in, out] copy. Rebuilt when the weight changes: its version counter
  // moves on every in-place update (an optimizer step, a checkpoint load). Thread-safe.
  at::Tensor weight_in_out();

  at::Tensor weight, bias;  // [out, in], [out]

  // Used by the autograd function.
  at::Tensor inputs_;   // [steps, batch, in]
  at::Tensor grads_;    // [steps, batch, out]
  std::vector<bool> recorded_;
  int64_t in_, out_;

 private:
  std::mutex weight_t_mu_;
  at::Tensor weight_t_;
  const void* weight_t_source_ = nullptr;
  uint32_t weight_t_version_ = 0;
};

}  // namespace langground::trainer
