#include "trainer/dense_gemm.h"

#include <string>

#include <ATen/ATen.h>
#include <oneapi/dnnl/dnnl.h>

namespace langground::trainer {
namespace {

// A 2-D operand as oneDNN's row-major GEMM wants it: the data, whether it is stored transposed,
// and its leading dimension. Empty when the strides fit neither layout.
struct Operand {
  const float* data = nullptr;
  char trans = 'N';
  int64_t ld = 0;
};

bool as_operand(const at::Tensor& t, Operand& op) {
  if (t.dim() != 2 || t.scalar_type() != at::kFloat || !t.device().is_cpu()) return false;
  const int64_t rows = t.size(0), cols = t.size(1);
  if (t.stride(1) == 1 && t.stride(0) >= std::max<int64_t>(1, cols)) {
    op = {t.data_ptr<float>(), 'N', t.stride(0)};
    return true;
  }
  if (t.stride(0) == 1 && t.stride(1) >= std::max<int64_t>(1, rows)) {
    op = {t.data_ptr<float>(), 'T', t.stride(1)};
    return true;
  }
  return false;
}

bool usable(const at::Tensor& a, const at::Tensor& b, Operand& oa, Operand& ob) {
  return a.size(0) > 0 && b.size(1) > 0 && a.size(1) > 0 && as_operand(a, oa) && as_operand(b, ob);
}

// c [m, n] (contiguous) = a @ b + beta * c.
void run(const Operand& a, const Operand& b, int64_t m, int64_t n, int64_t k, float beta, at::Tensor& c) {
  sgemm_row_major(a.trans == 'T', b.trans == 'T', m, n, k, a.data, a.ld, b.data, b.ld, beta,
                  c.data_ptr<float>(), n);
}

void check_shapes(const char* what, const at::Tensor& a, const at::Tensor& b) {
  TORCH_CHECK(a.dim() == 2 && b.dim() == 2 && a.size(1) == b.size(0), what,
              ": expects [m, k] @ [k, n], got ", a.sizes(), " @ ", b.sizes());
}

}  // namespace

void sgemm_row_major(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
                     int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  const dnnl_status_t st = dnnl_sgemm(trans_a ? 'T' : 'N', trans_b ? 'T' : 'N', m, n, k, 1.0f, a,
                                      lda, b, ldb, beta, c, ldc);
  TORCH_CHECK(st == dnnl_success, "oneDNN sgemm failed with status ", int(st), " for ", m, "x", k,
              " @ ", k, "x", n);
}

at::Tensor dense_mm(const at::Tensor& a, const at::Tensor& b) {
  check_shapes("dense_mm", a, b);
  Operand oa, ob;
  if (!usable(a, b, oa, ob)) return at::mm(a, b);
  at::Tensor c = at::empty({a.size(0), b.size(1)}, a.options());
  run(oa, ob, a.size(0), b.size(1), a.size(1), 0.0f, c);
  return c;
}

void dense_mm_accumulate(at::Tensor& out, const at::Tensor& a, const at::Tensor& b) {
  check_shapes("dense_mm_accumulate", a, b);
  TORCH_CHECK(out.dim() == 2 && out.size(0) == a.size(0) && out.size(1) == b.size(1),
              "dense_mm_accumulate: out is ", out.sizes(), ", the product is [", a.size(0), ", ",
              b.size(1), "]");
  Operand oa, ob;
  if (!out.is_contiguous() || out.scalar_type() != at::kFloat || !usable(a, b, oa, ob)) {
    out.addmm_(a, b);
    return;
  }
  run(oa, ob, a.size(0), b.size(1), a.size(1), 1.0f, out);
}

at::Tensor dense_linear(const at::Tensor& x, const at::Tensor& wt, const at::Tensor& bias) {
  check_shapes("dense_linear", x, wt);
  Operand ox, ow;
  if (!usable(x, wt, ox, ow) || bias.scalar_type() != at::kFloat) return at::addmm(bias, x, wt);
  // A fresh buffer: expand(...).contiguous() of a one-row product would alias the bias itself.
  at::Tensor out = at::empty({x.size(0), wt.size(1)}, x.options());
  out.copy_(bias.unsqueeze(0).expand_as(out));
  run(ox, ow, x.size(0), wt.size(1), x.size(1), 1.0f, out);
  return out;
}

bool weight_copy_is_faster(int64_t rows, int64_t out) {
  // The ISA oneDNN's kernels use (a DNNL_MAX_CPU_ISA setting included), fixed for the process,
  // so the choice (and hence the rounding) is the same for every call on one machine.
  static const bool avx512 =
      (dnnl_get_effective_cpu_isa() & dnnl_cpu_isa_avx512_core) == dnnl_cpu_isa_avx512_core;
  constexpr int64_t kWideOutputs = 1024;
  if (avx512) return rows >= 3;
  return out < kWideOutputs ? rows >= 2 : rows >= 32;
}

}  // namespace langground::trainer
