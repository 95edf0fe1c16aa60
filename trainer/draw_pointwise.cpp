#include "trainer/draw_pointwise.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

// Each kernel's body is compiled twice, for AVX2 + FMA (Haswell, Zen and later; every AVX-512
// CPU too) and for baseline x86-64, and the first call picks one for the process by the CPU's
// features. The helpers (and lambdas) are forced inline so that each copy builds them for its
// own instruction set.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LANGGROUND_AVX2 __attribute__((target("avx2,fma")))
#define LANGGROUND_INLINE inline __attribute__((always_inline))
#define LANGGROUND_INLINE_LAMBDA __attribute__((always_inline))
#else
#define LANGGROUND_AVX2
#define LANGGROUND_INLINE inline
#define LANGGROUND_INLINE_LAMBDA
#endif

namespace langground::trainer {
namespace {

// Eight floats in GCC's generic vector type: the AVX2 copy compiles its arithmetic to AVX, the
// baseline copy to pairs of SSE instructions. Loads and stores go through memcpy (unaligned).
// (All of it is inlined, so the warning about passing such vectors between functions is moot.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float F8 __attribute__((vector_size(32)));
typedef int32_t I8 __attribute__((vector_size(32)));
constexpr int64_t kLanes = 8;

LANGGROUND_INLINE F8 splat(float v) { return F8{v, v, v, v, v, v, v, v}; }
LANGGROUND_INLINE F8 load(const float* p) {
  F8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
LANGGROUND_INLINE void store(float* p, F8 v) { std::memcpy(p, &v, sizeof v); }
// The first `count` (< 8) lanes from p, the rest zero; and their store.
LANGGROUND_INLINE F8 load_partial(const float* p, int64_t count) {
  float tmp[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::memcpy(tmp, p, sizeof(float) * size_t(count));
  return load(tmp);
}
LANGGROUND_INLINE void store_partial(float* p, F8 v, int64_t count) {
  float tmp[kLanes];
  store(tmp, v);
  std::memcpy(p, tmp, sizeof(float) * size_t(count));
}

// exp(x), relative error < 2e-7 for x in [-87.3, 88]; 0 below that range and +inf above it (so
// no denormals come out: the sigmoid of a large negative input is 0, a far Gaussian tail 0).
// x = n ln2 + r with |r| <= ln2 / 2, exp(r) by the Cephes polynomial, 2^n through the exponent bits.
LANGGROUND_INLINE F8 exp_approx(F8 x_in) {
  F8 x = x_in < splat(-87.3f) ? splat(-87.3f) : x_in;
  x = x > splat(88.0f) ? splat(88.0f) : x;
  // Adding 1.5 * 2^23 rounds x log2(e) to an integer held in the float's low mantissa bits.
  const F8 shift = splat(12582912.0f);
  const F8 shifted = x * splat(1.44269504088896341f) + shift;
  const F8 n = shifted - shift;
  const I8 ni = (I8)shifted - (I8)shift;
  F8 r = x - n * splat(0.693359375f);
  r = r - n * splat(-2.12194440e-4f);
  F8 p = splat(1.9875691500e-4f);
  p = p * r + splat(1.3981999507e-3f);
  p = p * r + splat(8.3334519073e-3f);
  p = p * r + splat(4.1665795894e-2f);
  p = p * r + splat(1.6666665459e-1f);
  p = p * r + splat(5.0000001201e-1f);
  p = p * r * r + r + splat(1.0f);
  const I8 pow2 = (ni + 127) << 23;
  const F8 e = p * (F8)pow2;  // a vector cast keeps the bits
  const F8 out = x_in < splat(-87.3f) ? splat(0.0f) : e;
  return x_in > splat(88.0f) ? splat(__builtin_inff()) : out;
}

LANGGROUND_INLINE F8 sigmoid_approx(F8 x) { return splat(1.0f) / (splat(1.0f) + exp_approx(-x)); }
// 1 - 2 / (e^2x + 1): exact to ~1e-7 absolute, saturating cleanly at +-1.
LANGGROUND_INLINE F8 tanh_approx(F8 x) {
  return splat(1.0f) - splat(2.0f) / (exp_approx(splat(2.0f) * x) + splat(1.0f));
}

// Applies f to n elements, eight at a time: f(offset, count) with count 8 except for the tail.
template <typename F>
LANGGROUND_INLINE void for_lanes(int64_t n, F&& f) {
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) f(i, kLanes);
  if (i < n) f(i, n - i);
}
LANGGROUND_INLINE F8 load_n(const float* p, int64_t count) {
  return count == kLanes ? load(p) : load_partial(p, count);
}
LANGGROUND_INLINE void store_n(float* p, F8 v, int64_t count) {
  if (count == kLanes) store(p, v);
  else store_partial(p, v, count);
}

// One normalised Gaussian filter row: out[a] ~ exp(-(a + 1 - mu)^2 k), a = 0..size-1.
LANGGROUND_INLINE void gaussian_row(float mu, float k, int64_t size, float* out) {
  // The row's largest value sits at the pixel nearest mu (clamped to the image); subtracting
  // it keeps the nearest pixel at exp(0) = 1, however far outside the image mu lies.
  // The exponent relative to it, -k ((a - mu)^2 - (nearest - mu)^2), is factored as
  // -k (a - nearest)(a + nearest - 2 mu): exactly 0 at the nearest pixel however the compiler
  // contracts it into FMAs (a narrow filter far outside the image has k (nearest - mu)^2 ~ 1e9).
  const float nearest = std::min(std::max(std::nearbyint(mu), 1.0f), float(size));
  const F8 lane = F8{1, 2, 3, 4, 5, 6, 7, 8};
  F8 sum = splat(0.0f);
  for_lanes(size, [&](int64_t a, int64_t count) LANGGROUND_INLINE_LAMBDA {
    const F8 pixel = lane + splat(float(a));
    F8 e = exp_approx(splat(-k) * (pixel - splat(nearest)) * (pixel + splat(nearest - 2 * mu)));
    if (count < kLanes)
      for (int64_t l = count; l < kLanes; ++l) e[l] = 0;  // pixels past the row's end
    store_n(out + a, e, count);
    sum += e;
  });
  float total = 0;
  for (int64_t l = 0; l < kLanes; ++l) total += sum[l];
  const F8 inv = splat(1.0f / total);
  for_lanes(size, [&](int64_t a, int64_t count) LANGGROUND_INLINE_LAMBDA {
    store_n(out + a, load_n(out + a, count) * inv, count);
  });
}

LANGGROUND_INLINE void lstm_body(const float* gates, float* c, float* h, int64_t rows, int64_t hidden) {
  for (int64_t r = 0; r < rows; ++r) {
    const float* gi = gates + r * 4 * hidden;
    const float* gf = gi + hidden;
    const float* gg = gf + hidden;
    const float* go = gg + hidden;
    float* cr = c + r * hidden;
    float* hr = h + r * hidden;
    for_lanes(hidden, [&](int64_t j, int64_t count) LANGGROUND_INLINE_LAMBDA {
      const F8 cell = sigmoid_approx(load_n(gf + j, count)) * load_n(cr + j, count) +
                      sigmoid_approx(load_n(gi + j, count)) * tanh_approx(load_n(gg + j, count));
      store_n(cr + j, cell, count);
      store_n(hr + j, sigmoid_approx(load_n(go + j, count)) * tanh_approx(cell), count);
    });
  }
}

LANGGROUND_INLINE void error_image_body(const float* x, const float* canvas, float* out, int64_t n) {
  for_lanes(n, [&](int64_t i, int64_t count) LANGGROUND_INLINE_LAMBDA {
    store_n(out + i, load_n(x + i, count) - sigmoid_approx(load_n(canvas + i, count)), count);
  });
}

LANGGROUND_INLINE void filterbank_body(const float* raw, int64_t raw_stride, int64_t b, int64_t height,
                                       int64_t width, int64_t n, float* fx, float* fy, float* gamma) {
  const float delta_unit = float(std::max(width, height) - 1) / float(n - 1);  // delta at delta~ = 1
  for (int64_t i = 0; i < b; ++i) {
    const float* p = raw + i * raw_stride;
    const float gx = (float(width) + 1) / 2 * (p[0] + 1);
    const float gy = (float(height) + 1) / 2 * (p[1] + 1);
    const float k = 0.5f * std::exp(-p[2]);  // 1 / (2 sigma^2)
    const float delta = delta_unit * std::exp(p[3]);
    gamma[i] = std::exp(p[4]);
    for (int64_t row = 0; row < n; ++row) {
      const float offset = (float(row) - float(n - 1) / 2) * delta;
      gaussian_row(gx + offset, k, width, fx + (i * n + row) * width);
      gaussian_row(gy + offset, k, height, fy + (i * n + row) * height);
    }
  }
}

// The two builds of each body.
LANGGROUND_AVX2 void lstm_avx2(const float* g, float* c, float* h, int64_t rows, int64_t hidden) {
  lstm_body(g, c, h, rows, hidden);
}
void lstm_base(const float* g, float* c, float* h, int64_t rows, int64_t hidden) {
  lstm_body(g, c, h, rows, hidden);
}
LANGGROUND_AVX2 void error_image_avx2(const float* x, const float* canvas, float* out, int64_t n) {
  error_image_body(x, canvas, out, n);
}
void error_image_base(const float* x, const float* canvas, float* out, int64_t n) {
  error_image_body(x, canvas, out, n);
}
LANGGROUND_AVX2 void filterbank_avx2(const float* raw, int64_t stride, int64_t b, int64_t height,
                                     int64_t width, int64_t n, float* fx, float* fy, float* gamma) {
  filterbank_body(raw, stride, b, height, width, n, fx, fy, gamma);
}
void filterbank_base(const float* raw, int64_t stride, int64_t b, int64_t height, int64_t width,
                     int64_t n, float* fx, float* fy, float* gamma) {
  filterbank_body(raw, stride, b, height, width, n, fx, fy, gamma);
}

std::atomic<bool> force_baseline{false};

bool cpu_has_avx2_fma() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has && !force_baseline.load(std::memory_order_relaxed);
#else
  return false;
#endif
}

#pragma GCC diagnostic pop

}  // namespace

void use_baseline_pointwise_kernels(bool baseline) { force_baseline.store(baseline); }
bool pointwise_kernels_use_avx2() { return cpu_has_avx2_fma(); }

void lstm_cell_pointwise(const float* gates, float* c, float* h, int64_t rows, int64_t hidden) {
  (cpu_has_avx2_fma() ? lstm_avx2 : lstm_base)(gates, c, h, rows, hidden);
}

void error_image(const float* x, const float* canvas, float* out, int64_t n) {
  (cpu_has_avx2_fma() ? error_image_avx2 : error_image_base)(x, canvas, out, n);
}

void gaussian_filterbank(const float* raw, int64_t raw_stride, int64_t b, int64_t height,
                         int64_t width, int64_t n, float* fx, float* fy, float* gamma) {
  (cpu_has_avx2_fma() ? filterbank_avx2 : filterbank_base)(raw, raw_stride, b, height, width, n, fx, fy,
                                                            gamma);
}

}  // namespace langground::trainer
