#include "trainer/filterbank.h"

#include "trainer/dense_gemm.h"
#include "trainer/draw_pointwise.h"

#include <algorithm>

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/autograd.h>

#include <dlfcn.h>

// Fortran BLAS dgemm for the double-precision path (gradient checks), resolved from the library
// LibTorch itself loads (libblas.so.3), so no BLAS development package is needed to build.
namespace {
using DgemmFn = void (*)(const char*, const char*, const int*, const int*, const int*, const double*,
                         const double*, const int*, const double*, const int*, const double*,
                         double*, const int*);
template <typename Fn>
Fn blas_symbol(const char* name) {
  static_assert(sizeof(Fn) == sizeof(void*), "function pointer size");
  void* p = dlsym(RTLD_DEFAULT, name);
  TORCH_CHECK(p, "the BLAS routine ", name, " is not loaded (LibTorch links libblas.so.3)");
  return reinterpret_cast<Fn>(p);
}
}  // namespace

namespace langground::trainer {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Row-major C[m, n] = op(A)[m, k] op(B)[k, n]. Float goes to oneDNN: on the read and write
// shapes (e.g. 216x128 @ 128x15, 72x15 @ 15x384 at 128x72) its sgemm takes 0.5-0.6x OpenBLAS's
// time per call on an AVX2 CPU (measured one thread), whose packing and C-scaling passes dominate
// products this small. Inside the parallel region each call runs on its own thread.
void gemm(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
          float* c, int ldc) {
  sgemm_row_major(ta, tb, m, n, k, a, lda, b, ldb, 0.0f, c, ldc);
}
// Column-major BLAS sees the transposes swapped.
void gemm(bool ta, bool tb, int m, int n, int k, const double* a, int lda, const double* b, int ldb,
          double* c, int ldc) {
  static const DgemmFn dgemm = blas_symbol<DgemmFn>("dgemm_");
  const double one = 1, zero = 0;
  dgemm(tb ? "T" : "N", ta ? "T" : "N", &n, &m, &k, &one, b, &ldb, a, &lda, &zero, c, &ldc);
}

// The per-image products of a read or write are a few tiny GEMMs (e.g. 192x64x15); at::bmm runs
// them one after another with per-slice tensor overhead. Here each thread takes a share of the
// batch and calls the GEMM directly (single-threaded inside the parallel region).
template <typename F>
void per_image(int64_t b, F&& f) {
  at::parallel_for(0, b, 1, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) f(i);
  });
}

// G = F_Y X F_X^T per plane. X: [b, H, C, W]; Fx: [b, N, W]; Fy: [b, N, H] -> [b, N, C, N].
struct BilinearRead : torch::autograd::Function<BilinearRead> {
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& x_in, const at::Tensor& fx_in,
                            const at::Tensor& fy_in) {
    const at::Tensor x = x_in.contiguous(), fx = fx_in.contiguous(), fy = fy_in.contiguous();
    const int64_t b = x.size(0), h = x.size(1), c = x.size(2), w = x.size(3), n = fx.size(1);
    at::Tensor t1 = at::empty({b, h * c, n}, x.options());  // X F_X^T
    at::Tensor g = at::empty({b, n, c, n}, x.options());
    AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "bilinear_read", [&] {
      const scalar_t *px = x.data_ptr<scalar_t>(), *pfx = fx.data_ptr<scalar_t>(),
                     *pfy = fy.data_ptr<scalar_t>();
      scalar_t *pt = t1.data_ptr<scalar_t>(), *pg = g.data_ptr<scalar_t>();
      per_image(b, [&](int64_t i) {
        scalar_t* ti = pt + i * h * c * n;
        gemm(false, true, int(h * c), int(n), int(w), px + i * h * c * w, int(w), pfx + i * n * w,
             int(w), ti, int(n));
        gemm(false, false, int(n), int(c * n), int(h), pfy + i * n * h, int(h), ti, int(c * n),
             pg + i * n * c * n, int(c * n));
      });
    });
    ctx->save_for_backward({x, fx, fy, t1});
    return g;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const at::Tensor &x = saved[0], &fx = saved[1], &fy = saved[2], &t1 = saved[3];
    const at::Tensor dg = grads[0].contiguous();
    const int64_t b = x.size(0), h = x.size(1), c = x.size(2), w = x.size(3), n = fx.size(1);
    const bool need_x = ctx->needs_input_grad(0);
    at::Tensor dt1 = at::empty({b, h, c * n}, x.options());
    at::Tensor dfx = at::empty_like(fx), dfy = at::empty_like(fy);
    at::Tensor dx = need_x ? at::empty_like(x) : at::Tensor();
    AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "bilinear_read_backward", [&] {
      const scalar_t *px = x.data_ptr<scalar_t>(), *pfx = fx.data_ptr<scalar_t>(),
                     *pfy = fy.data_ptr<scalar_t>(), *pt = t1.data_ptr<scalar_t>(),
                     *pdg = dg.data_ptr<scalar_t>();
      scalar_t *pdt = dt1.data_ptr<scalar_t>(), *pdfx = dfx.data_ptr<scalar_t>(),
               *pdfy = dfy.data_ptr<scalar_t>(), *pdx = need_x ? dx.data_ptr<scalar_t>() : nullptr;
      per_image(b, [&](int64_t i) {
        const scalar_t* dgi = pdg + i * n * c * n;
        const scalar_t* ti = pt + i * h * c * n;
        scalar_t* dti = pdt + i * h * c * n;
        // dFy = dG T1^T (T1 seen as [H, C*N]); dT1 = Fy^T dG.
        gemm(false, true, int(n), int(h), int(c * n), dgi, int(c * n), ti, int(c * n),
             pdfy + i * n * h, int(h));
        gemm(true, false, int(h), int(c * n), int(n), pfy + i * n * h, int(h), dgi, int(c * n), dti,
             int(c * n));
        // dFx = dT1^T X (dT1 seen as [H*C, N]); dX = dT1 Fx.
        gemm(true, false, int(n), int(w), int(h * c), dti, int(n), px + i * h * c * w, int(w),
             pdfx + i * n * w, int(w));
        if (pdx)
          gemm(false, false, int(h * c), int(w), int(n), dti, int(n), pfx + i * n * w, int(w),
               pdx + i * h * c * w, int(w));
      });
    });
    return {dx, dfx, dfy};
  }
};

// O = F_Y^T P F_X per plane. P: [b, N, C, N]; Fx: [b, N, W]; Fy: [b, N, H] -> [b, H, C, W].
struct BilinearWrite : torch::autograd::Function<BilinearWrite> {
  static at::Tensor forward(AutogradContext* ctx, const at::Tensor& p_in, const at::Tensor& fx_in,
                            const at::Tensor& fy_in) {
    const at::Tensor p = p_in.contiguous(), fx = fx_in.contiguous(), fy = fy_in.contiguous();
    const int64_t b = p.size(0), n = p.size(1), c = p.size(2), w = fx.size(2), h = fy.size(2);
    at::Tensor u = at::empty({b, n, c * w}, p.options());  // P F_X
    at::Tensor o = at::empty({b, h, c, w}, p.options());
    AT_DISPATCH_FLOATING_TYPES(p.scalar_type(), "bilinear_write", [&] {
      const scalar_t *pp = p.data_ptr<scalar_t>(), *pfx = fx.data_ptr<scalar_t>(),
                     *pfy = fy.data_ptr<scalar_t>();
      scalar_t *pu = u.data_ptr<scalar_t>(), *po = o.data_ptr<scalar_t>();
      per_image(b, [&](int64_t i) {
        scalar_t* ui = pu + i * n * c * w;
        gemm(false, false, int(n * c), int(w), int(n), pp + i * n * c * n, int(n), pfx + i * n * w,
             int(w), ui, int(w));
        gemm(true, false, int(h), int(c * w), int(n), pfy + i * n * h, int(h), ui, int(c * w),
             po + i * h * c * w, int(c * w));
      });
    });
    ctx->save_for_backward({p, fx, fy, u});
    return o;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const at::Tensor &p = saved[0], &fx = saved[1], &fy = saved[2], &u = saved[3];
    const at::Tensor dout = grads[0].contiguous();
    const int64_t b = p.size(0), n = p.size(1), c = p.size(2), w = fx.size(2), h = fy.size(2);
    at::Tensor du = at::empty({b, n, c * w}, p.options());
    at::Tensor dp = at::empty_like(p), dfx = at::empty_like(fx), dfy = at::empty_like(fy);
    AT_DISPATCH_FLOATING_TYPES(p.scalar_type(), "bilinear_write_backward", [&] {
      const scalar_t *pp = p.data_ptr<scalar_t>(), *pfx = fx.data_ptr<scalar_t>(),
                     *pfy = fy.data_ptr<scalar_t>(), *pu = u.data_ptr<scalar_t>(),
                     *pdo = dout.data_ptr<scalar_t>();
      scalar_t *pdu = du.data_ptr<scalar_t>(), *pdp = dp.data_ptr<scalar_t>(),
               *pdfx = dfx.data_ptr<scalar_t>(), *pdfy = dfy.data_ptr<scalar_t>();
      per_image(b, [&](int64_t i) {
        const scalar_t* doi = pdo + i * h * c * w;
        const scalar_t* ui = pu + i * n * c * w;
        scalar_t* dui = pdu + i * n * c * w;
        // dU = Fy dO; dFy = U dO^T (both seen as [., C*W]).
        gemm(false, false, int(n), int(c * w), int(h), pfy + i * n * h, int(h), doi, int(c * w),
             dui, int(c * w));
        gemm(false, true, int(n), int(h), int(c * w), ui, int(c * w), doi, int(c * w),
             pdfy + i * n * h, int(h));
        // dP = dU Fx^T, dFx = P^T dU (seen as [N*C, .]).
        gemm(false, true, int(n * c), int(n), int(w), dui, int(w), pfx + i * n * w, int(w),
             pdp + i * n * c * n, int(n));
        gemm(true, false, int(n), int(w), int(n * c), pp + i * n * c * n, int(n), dui, int(w),
             pdfx + i * n * w, int(w));
      });
    });
    return {dp, dfx, dfy};
  }
};

// [b, N, size] rows of normalised Gaussians centred at mu [b, N, 1]. The normalisation is a
// softmax over the pixel axis: exactly exp(-d^2 / 2 sigma^2) / Z, but computed relative to the
// row's largest value, so a filter whose centre lies far outside the image still sums to 1
// (it collapses onto the nearest edge pixels) instead of dividing 0 by 0.
at::Tensor gaussian_rows(const at::Tensor& mu, const at::Tensor& inv_two_sigma2, int64_t size) {
  // Pixel coordinates run 1..size, the convention the centre formula (size+1)/2 assumes.
  at::Tensor a = at::arange(1, size + 1, mu.options()).view({1, 1, size});
  at::Tensor d = a - mu;
  return at::softmax(-(d * d) * inv_two_sigma2.unsqueeze(-1), -1);
}

}  // namespace

Filterbank make_filterbank(const at::Tensor& raw, int64_t height, int64_t width, int64_t n) {
  TORCH_CHECK(raw.dim() == 2 && raw.size(1) == 5, "attention parameters must be [b, 5], got ",
              raw.sizes());
  TORCH_CHECK(n >= 2, "attention grid size N must be >= 2, got ", n);
  if (!(at::GradMode::is_enabled() && raw.requires_grad()) && raw.scalar_type() == at::kFloat &&
      raw.device().is_cpu() && raw.stride(1) == 1) {
    // No gradient wanted: the fused loop (draw_pointwise.h), the same formulas as below.
    const int64_t b = raw.size(0);
    Filterbank f{at::empty({b, n, width}, raw.options()), at::empty({b, n, height}, raw.options()),
                 at::empty({b, 1}, raw.options())};
    const float* pr = raw.data_ptr<float>();
    float *px = f.fx.data_ptr<float>(), *py = f.fy.data_ptr<float>(), *pg = f.gamma.data_ptr<float>();
    at::parallel_for(0, b, 8, [&](int64_t begin, int64_t end) {
      gaussian_filterbank(pr + begin * raw.stride(0), raw.stride(0), end - begin, height, width, n,
                          px + begin * n * width, py + begin * n * height, pg + begin);
    });
    return f;
  }
  at::Tensor gx = (double(width) + 1) / 2 * (raw.select(1, 0).unsqueeze(1) + 1);  // [b, 1]
  at::Tensor gy = (double(height) + 1) / 2 * (raw.select(1, 1).unsqueeze(1) + 1);
  at::Tensor log_sigma2 = raw.select(1, 2).unsqueeze(1);
  at::Tensor delta = double(std::max(width, height) - 1) / double(n - 1) *
                     at::exp(raw.select(1, 3).unsqueeze(1));
  at::Tensor gamma = at::exp(raw.select(1, 4).unsqueeze(1));
  at::Tensor offsets = at::arange(n, raw.options()).sub_(double(n - 1) / 2).view({1, n});
  at::Tensor mu_x = (gx + offsets * delta).unsqueeze(-1);  // [b, N, 1]
  at::Tensor mu_y = (gy + offsets * delta).unsqueeze(-1);
  at::Tensor inv_two_sigma2 = 0.5 * at::exp(-log_sigma2);  // [b, 1]
  return {gaussian_rows(mu_x, inv_two_sigma2, width), gaussian_rows(mu_y, inv_two_sigma2, height),
          gamma};
}

at::Tensor read_glimpse(const at::Tensor& images, const Filterbank& f) {
  TORCH_CHECK(images.dim() == 4 && images.size(0) == f.fx.size(0) &&
                  images.size(1) == f.fy.size(2) && images.size(3) == f.fx.size(2),
              "read_glimpse: images [b, H, C, W] ", images.sizes(), " do not fit filters ",
              f.fx.sizes(), " / ", f.fy.sizes());
  // gamma scales the small glimpse, not the image.
  return BilinearRead::apply(images, f.fx, f.fy) * f.gamma.view({-1, 1, 1, 1});
}

at::Tensor write_patch(const at::Tensor& patch, const Filterbank& f) {
  TORCH_CHECK(patch.dim() == 4 && patch.size(0) == f.fx.size(0) && patch.size(1) == f.fx.size(1) &&
                  patch.size(3) == f.fx.size(1),
              "write_patch: patch [b, N, C, N] ", patch.sizes(), " does not fit filters ",
              f.fx.sizes());
  // 1/gamma scales the small patch before it is spread over the image.
  return BilinearWrite::apply(patch / f.gamma.view({-1, 1, 1, 1}), f.fx, f.fy);
}

at::Tensor chw_to_hcw(const at::Tensor& x) { return x.permute({0, 2, 1, 3}).contiguous(); }
at::Tensor hcw_to_chw(const at::Tensor& x) { return x.permute({0, 2, 1, 3}).contiguous(); }

}  // namespace langground::trainer
