// `langground-train bench-draw`: throughput of the paper's beta-DRAW configuration on random
// frames: training (forward + backward + Adam) at batch 64, encoding at batch 1, 16 and 64.
#pragma once

#include <cstdint>
#include <string>

namespace langground::trainer {

struct BenchDrawOptions {
  int64_t train_iters = 10;  // timed training steps (after warm-up)
  int64_t encode_iters = 10;  // timed encode calls per batch size
  std::string kind = "draw";
  int64_t hidden = 512;  // DRAW's encoder and decoder LSTMs
  int64_t width = 64, height = 64;
};

struct BenchDrawResult {
  double train_frames_per_s = 0;
  double encode_frames_per_s[3] = {0, 0, 0};  // batch 1, 16, 64
};

// Prints a report to stdout and returns the numbers.
BenchDrawResult bench_draw(const BenchDrawOptions& options);

}  // namespace langground::trainer
