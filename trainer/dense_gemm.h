// Dense float GEMMs of the models' big layers (DRAW's LSTMs and heads), run by oneDNN.
//
// LibTorch sends matrix products to the system BLAS. Where that BLAS is pinned to older kernels
// (OPENBLAS_CORETYPE=Haswell on an AVX-512 CPU, a setting this project leaves alone), oneDNN,
// which LibTorch already loads for its convolutions, picks the CPU's widest kernels itself: on
// this project's 2-core AVX-512 machine it runs DRAW's layer shapes 1.3-1.9x faster per thread.
// It uses the calling thread's OpenMP thread count (torch::set_num_threads).
//
// Only float CPU tensors with a unit stride on one axis take this path; anything else (double
// for gradient checks, odd strides) goes to the equivalent ATen op, so results never depend on
// the input layout beyond rounding.
#pragma once

#include <ATen/core/Tensor.h>

namespace langground::trainer {

// a [m, k] @ b [k, n] -> a new [m, n] tensor.
at::Tensor dense_mm(const at::Tensor& a, const at::Tensor& b);
// out [m, n] += a [m, k] @ b [k, n]; out must be contiguous.
void dense_mm_accumulate(at::Tensor& out, const at::Tensor& a, const at::Tensor& b);
// x [b, in] @ w [in, out] + bias [out] -> [b, out]: a linear layer whose weight is given as its
// transpose. oneDNN runs the batch-64 layer shapes ~1.45x faster with this operand stored [in, out]
// (M64 N2048 K2374: 385 vs 265 GFLOP/s on 2 threads), so callers keep such a copy (StepLinear).
at::Tensor dense_linear(const at::Tensor& x, const at::Tensor& w, const at::Tensor& bias);

// Whether x [rows, in] @ W^T runs faster on this CPU with W given as an [in, out] copy than as
// the [out, in] weight itself (oneDNN's sgemm; measured on DRAW's shapes, one and two threads).
// With AVX-512: the copy from 3 rows up (2.6x at 8 rows on the encoder LSTM, 1.45x at 64; the
// weight itself 1.6x at 1-2 rows). With AVX2 only: the copy for narrow layers (the 235-output
// head: 1.1-1.8x from 2 rows), but the weight itself for wide ones below 32 rows (the 2,048-output
// LSTMs: 1.8-2.6x at 8-16 rows, the frozen encoder's batch in A3C; level from 32 rows up).
bool weight_copy_is_faster(int64_t rows, int64_t out);

// Row-major c [m, n] = op(a) [m, k] @ op(b) [k, n] + beta * c on raw buffers (oneDNN's sgemm),
// for callers that run many small products themselves (the filterbank's per-image reads and
// writes). Throws with the shape on failure.
void sgemm_row_major(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                     int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc);

}  // namespace langground::trainer
