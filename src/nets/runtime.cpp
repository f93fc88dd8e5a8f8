#include "tograsp/nets/runtime.hpp"

#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <mutex>

#include "tograsp/core/parallel.hpp"

namespace tograsp::nets {

int set_threads(int threads) {
  const int n = core::resolve_threads(threads);
  static std::once_flag interop_once;
  // Inter-op threads can be set only before the first parallel work; later calls keep them.
  std::call_once(interop_once, [n] { torch::set_num_interop_threads(n); });
  torch::set_num_threads(n);
  return torch::get_num_threads();
}

int threads() {
  return torch::get_num_threads();
}

std::string blas_library() {
  // Force the BLAS to be loaded and used, then look at what the process has mapped.
  (void)torch::mm(torch::ones({64, 64}), torch::ones({64, 64})).sum().item<float>();
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    const std::string name = std::filesystem::path(path).filename().string();
    if (name.rfind("libblas.so", 0) == 0 || name.rfind("libopenblas", 0) == 0 ||
        name.rfind("libmkl", 0) == 0) {
      std::error_code ec;
      const auto real = std::filesystem::canonical(path, ec);
      return ec ? path : real.string();
    }
  }
  return "";
}

bool reference_blas_in_use() {
  const std::string lib = blas_library();
  return lib.find("/blas/libblas.so") != std::string::npos;
}

}  // namespace tograsp::nets
