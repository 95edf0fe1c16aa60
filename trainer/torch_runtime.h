// Process-wide LibTorch set-up for fast CPU training and inference, called once at start-up
// before any tensor operation: allocator settings (keep freed memory instead of unmapping and
// faulting it in again every step), flush-to-zero for denormals (the filterbank's Gaussian tails
// underflow into denormals, which cost 2.4x), and an explicit thread count (LibTorch defaults to
// 1 here). Threads that run models must also call enable_flush_denormal() themselves.
#pragma once

#include <string>

namespace langground::trainer {

// threads <= 0: all cores.
void init_torch_runtime(int threads = 0);
void enable_flush_denormal();
// Whether this thread flushes denormals (MXCSR FTZ and DAZ bits set).
bool flush_denormal_enabled();
int torch_threads();
// The BLAS library LibTorch resolves to, e.g. "OpenBLAS 0.3.21 (openmp) .../libblas.so.3".
std::string blas_description();

}  // namespace langground::trainer
