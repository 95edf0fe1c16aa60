// Portable draws from a seeded 64-bit Mersenne Twister. The standard distributions are
// implementation-defined, so episodes would differ between standard libraries; these are not.
#pragma once

#include <cstdint>
#include <random>

namespace langground::sim {

// Uniform integer in [lo, hi] (inclusive), unbiased (rejection sampling).
inline int64_t uniform_int(std::mt19937_64& rng, int64_t lo, int64_t hi) {
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
  if (span == 0) return static_cast<int64_t>(rng());  // full 64-bit range
  const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  uint64_t v;
  do v = rng(); while (v >= limit);
  return lo + static_cast<int64_t>(v % span);
}

// Uniform double in [lo, hi) with 53 random bits.
inline double uniform_real(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

}  // namespace langground::sim
