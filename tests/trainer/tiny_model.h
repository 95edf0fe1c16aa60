// Tiny model configurations and synthetic frames for fast tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "trainer/dataset.h"
#include "trainer/model_config.h"

namespace langground::trainer::testing {

inline ModelConfig tiny_config(const std::string& kind = "draw") {
  ModelConfig c;
  c.kind = kind;
  c.channels = 3;
  c.height = 16;
  c.width = 16;
  c.steps = 3;
  c.glimpse = 4;
  c.enc_hidden = 12;
  c.dec_hidden = 12;
  c.z_per_step = 4;
  return c;
}

// Frames with a coloured square on a dark background, placed by k: structure to learn.
inline std::vector<uint8_t> synthetic_frame(int k, int h = 16, int w = 16) {
  std::vector<uint8_t> f(size_t(3 * h * w), 20);
  const int x0 = (k * 5) % (w - 6), y0 = (k * 3) % (h - 6);
  for (int c = 0; c < 3; ++c)
    for (int y = y0; y < y0 + 6; ++y)
      for (int x = x0; x < x0 + 6; ++x) f[size_t((c * h + y) * w + x)] = uint8_t(c == k % 3 ? 230 : 90);
  return f;
}

inline void write_synthetic_dataset(const std::string& dir, int frames) {
  DatasetInfo info;
  info.height = 16;
  info.width = 16;
  DatasetWriter w(dir, info);
  for (int k = 0; k < frames; ++k) w.append(synthetic_frame(k).data());
  w.end_episode();
  w.finish();
}

}  // namespace langground::trainer::testing
