#include "trainer/torch_runtime.h"

#include <dlfcn.h>
#include <link.h>
#include <malloc.h>
#include <unistd.h>
#include <xmmintrin.h>

#include <climits>
#include <cstdlib>
#include <fstream>
#include <string>

#include <ATen/Parallel.h>
#include <torch/torch.h>

namespace langground::trainer {

void enable_flush_denormal() { at::globalContext().setFlushDenormal(true); }

void init_torch_runtime(int threads) {
  // glibc would otherwise return the big per-step activations to the OS and fault them back in
  // every step (about 50k page faults per batch-64 DRAW step). 32 MiB is the largest mmap
  // threshold glibc accepts on 64-bit; the weight gradients (19 MiB) stay on the heap.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
  enable_flush_denormal();
  if (threads <= 0) threads = int(std::max<long>(1, ::sysconf(_SC_NPROCESSORS_ONLN)));
  torch::set_num_threads(threads);
  // OpenMP workers inherit the creating thread's MXCSR, but set it in each explicitly too.
  at::parallel_for(0, threads, 1, [](int64_t, int64_t) { enable_flush_denormal(); });
}

bool flush_denormal_enabled() { return (_mm_getcsr() & 0x8040) == 0x8040; }

int torch_threads() { return torch::get_num_threads(); }

std::string blas_description() {
  std::string config;
  using ConfigFn = char* (*)();
  if (auto fn = reinterpret_cast<ConfigFn>(dlsym(RTLD_DEFAULT, "openblas_get_config")))
    config = std::string("OpenBLAS ") + fn();
  std::string lib;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("blas") != std::string::npos) {
          char real[PATH_MAX];
          auto* out = static_cast<std::string*>(data);
          if (!out->empty()) *out += ", ";
          *out += realpath(name.c_str(), real) ? std::string(real) : name;
        }
        return 0;
      },
      &lib);
  if (config.empty()) config = lib.find("openblas") != std::string::npos ? "OpenBLAS" : "reference BLAS";
  std::string out = config + " [" + (lib.empty() ? std::string("no BLAS library loaded") : lib) + "]";
  // The kernel set OpenBLAS chose (OPENBLAS_CORETYPE overrides its CPU detection).
  using CoreNameFn = char* (*)();
  if (auto corename = reinterpret_cast<CoreNameFn>(dlsym(RTLD_DEFAULT, "openblas_get_corename"))) {
    const char* forced = std::getenv("OPENBLAS_CORETYPE");
    out += std::string("\nBLAS kernels: ") + corename() +
           (forced ? std::string(" (OPENBLAS_CORETYPE=") + forced + ")" : std::string(" (detected)"));
    __builtin_cpu_init();
    const std::string core = corename();
    if (forced && __builtin_cpu_supports("avx512f") && (core == "Haswell" || core == "Zen"))
      out += "\nnote: OPENBLAS_CORETYPE forces AVX2 kernels on a CPU with AVX-512; without it "
             "OpenBLAS picks its AVX-512 kernels (about 1.5x faster DRAW training here)";
  }
  return out;
}

}  // namespace langground::trainer
