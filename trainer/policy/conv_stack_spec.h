// The A3C-GA conv stack (Chaplot et al.): 3 -> 128 (8x8, stride 4), 128 -> 64 (4x4, s2),
// 64 -> 64 (4x4, s2), ReLU after each; 3x168x300 -> 64x8x17. One table for the policy and the
// benchmark that measures it.
#pragma once

#include <cstdint>

namespace langground::trainer {

struct ConvLayerSpec {
  int64_t in_channels, out_channels, kernel, stride;
  int64_t output_size(int64_t input) const { return (input - kernel) / stride + 1; }  // no padding
};

inline constexpr ConvLayerSpec kA3CGAConvStack[3] = {{3, 128, 8, 4}, {128, 64, 4, 2}, {64, 64, 4, 2}};

// Spatial size after the whole stack.
inline int64_t a3cga_conv_output_size(int64_t input) {
  for (const ConvLayerSpec& l : kA3CGAConvStack) input = l.output_size(input);
  return input;
}

}  // namespace langground::trainer
