// Small tensor helpers shared by the trainer's model tests.
#pragma once

#include <cstdint>
#include <initializer_list>

#include <ATen/ATen.h>

namespace langground::trainer::test {

// Standard normal values from their own seeded generator (no global RNG).
inline at::Tensor seeded_randn(std::initializer_list<int64_t> shape, uint64_t seed) {
  at::Generator g = at::make_generator<at::CPUGeneratorImpl>(seed);
  return at::randn(shape, g, at::kFloat);
}

inline double max_abs_diff(const at::Tensor& a, const at::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

}  // namespace langground::trainer::test
