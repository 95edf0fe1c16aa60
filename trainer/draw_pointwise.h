// Fused float kernels for beta-DRAW's inference pass (the frozen encoder in A3C, `encode`):
// the element-wise pieces of a glimpse in one loop each instead of a chain of ATen ops.
//
// At the encoder's batch of 16 frames, each ATen element-wise op costs a few microseconds of
// dispatch and allocation for a few thousand elements, and a glimpse had ~100 of them
// (the filterbank's Gaussians, the LSTM gates, the error image): ~15% of an encode. These
// loops do the same arithmetic with one exp approximation (relative error < 2e-7 where exp is a
// normal float, so results match the ATen path to ~1e-6) and are compiled for AVX2 + FMA as well as
// for baseline x86-64, picked by the CPU's features at the first call.
//
// Torch-free: raw row-major buffers, the caller checks shapes. The training path keeps the ATen
// ops (autograd needs them); tests hold the two paths equal.
#pragma once

#include <cstdint>

namespace langground::trainer {

// LSTM cell from its pre-activations. gates [rows, 4 * hidden] in the order i, f, g, o (row
// stride 4 * hidden); c [rows, hidden] is updated in place; h [rows, hidden] receives the output.
// c = sigmoid(f) c + sigmoid(i) tanh(g), h = sigmoid(o) tanh(c).
void lstm_cell_pointwise(const float* gates, float* c, float* h, int64_t rows, int64_t hidden);

// out = x - sigmoid(canvas), n elements (DRAW's error image).
void error_image(const float* x, const float* canvas, float* out, int64_t n);

// DRAW's attention filters (filterbank.h has the formulas) from raw [b, 5] parameters (row
// stride raw_stride): fx [b, n, width], fy [b, n, height], gamma [b]. Each filter row is a
// normalised Gaussian, computed relative to its largest value, so a filter centred far outside
// the image still sums to 1.
void gaussian_filterbank(const float* raw, int64_t raw_stride, int64_t b, int64_t height,
                         int64_t width, int64_t n, float* fx, float* fy, float* gamma);

// Whether the kernels run their AVX2 + FMA build in this process; and, for tests, a switch to the
// baseline x86-64 build on a CPU that has AVX2 (so both builds are checked on one machine).
bool pointwise_kernels_use_avx2();
void use_baseline_pointwise_kernels(bool baseline);

}  // namespace langground::trainer
