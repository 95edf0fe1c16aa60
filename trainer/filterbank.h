// DRAW's Gaussian attention (Gregor et al. 2015), batched over the batch and the colour planes.
//
// Five raw parameters per image come from a linear layer on the decoder state:
//   (gx~, gy~, log sigma^2, log delta~, log gamma)
//   gx = (A+1)/2 (gx~+1), gy = (B+1)/2 (gy~+1), delta = (max(A,B)-1)/(N-1) exp(log delta~)
//   mu_i = g + (i - N/2 - 0.5) delta (i = 1..N), F[i,a] = exp(-(a - mu_i)^2 / (2 sigma^2)) / Z
// with A = width, B = height and each filter row normalised to sum 1 (also for a filter centred
// outside the image, which then rests on the nearest edge pixels).
//
// Images are held as [batch, H, C, W] ("HCW") so that both matmuls of a read or write act on
// all colour planes at once with plain batched matmuls and no transposed copies: x F_X^T is one
// [b, H*C, W] x [b, W, N] product, F_Y (.) one [b, N, H] x [b, H, C*N] product. Glimpses and
// write patches are [batch, N, C, N]. Works in float and double.
#pragma once

#include <cstdint>

#include <ATen/core/Tensor.h>

namespace langground::trainer {

struct Filterbank {
  at::Tensor fx;     // [b, N, W]
  at::Tensor fy;     // [b, N, H]
  at::Tensor gamma;  // [b, 1] intensity
};

// raw: [b, 5] as above.
Filterbank make_filterbank(const at::Tensor& raw, int64_t height, int64_t width, int64_t n);

// images: [b, H, C, W] -> gamma * F_Y x F_X^T per plane: [b, N, C, N].
at::Tensor read_glimpse(const at::Tensor& images, const Filterbank& f);
// patch: [b, N, C, N] -> (1/gamma) F_Y^T w F_X per plane: [b, H, C, W].
at::Tensor write_patch(const at::Tensor& patch, const Filterbank& f);

// Layout helpers: [b, C, H, W] <-> [b, H, C, W].
at::Tensor chw_to_hcw(const at::Tensor& x);
at::Tensor hcw_to_chw(const at::Tensor& x);

}  // namespace langground::trainer
