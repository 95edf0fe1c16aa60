// `langground-train bench-conv`: where the A3C-GA baseline's compute goes on this CPU. Measures the
// core's GEMM ceiling (fp32, bf16), each conv layer's forward and backward in both precisions as
// the policy runs them (fp32 NCHW, bf16 channels-last), and the policy's rollout rate: 20 steps of
// one batch with the graph kept, then backward, i.e. one A3C update's compute without the envs. The
// backward is also split into its input- and weight-gradient products, to show which one is slow.
#pragma once

#include <cstdint>

namespace langground::trainer {

struct BenchConvOptions {
  int64_t batch = 8;   // envs per worker
  int64_t iters = 5;   // timed repetitions per measurement (median reported)
  int64_t frame_height = 168, frame_width = 300;
};

struct BenchConvResult {
  double gemm_gflops[2] = {0, 0};           // fp32, bf16
  double rollout_steps_per_s[2] = {0, 0};   // fp32, bf16
};

// Prints a report to stdout and returns the headline numbers.
BenchConvResult bench_conv(const BenchConvOptions& options);

}  // namespace langground::trainer
