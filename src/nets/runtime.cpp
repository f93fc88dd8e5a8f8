#include "tograsp/nets/runtime.hpp"

#include <dlfcn.h>
#include <malloc.h>
#include <torch/torch.h>

#include <filesystem>
#include <mutex>

#include "tograsp/core/parallel.hpp"

namespace tograsp::nets {

int set_threads(int threads) {
  const int n = core::resolve_threads(threads);
  static std::once_flag interop_once;
  // Inter-op threads can be set only before the first parallel work; later calls keep them.
  std::call_once(interop_once, [n] {
    torch::set_num_interop_threads(n);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest; fixing it also stops its adaptation
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  });
  torch::set_num_threads(n);
  return torch::get_num_threads();
}

int threads() {
  return torch::get_num_threads();
}

std::string blas_library() {
  // The sgemm_ that LibTorch's calls bind to: the first definition in the global lookup scope.
  // Another BLAS linked earlier (ATLAS, through Debian's Ceres) would win over libblas.so.3.
  void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_");
  Dl_info info;
  if (!sgemm || !dladdr(sgemm, &info) || !info.dli_fname) return "";
  std::error_code ec;
  const auto real = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::string(info.dli_fname) : real.string();
}

bool slow_blas_in_use() {
  const std::string lib = blas_library();
  return lib.empty() || lib.find("/blas/libblas.so") != std::string::npos ||
         lib.find("atlas") != std::string::npos;
}

}  // namespace tograsp::nets
