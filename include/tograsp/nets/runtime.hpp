#pragma once
// LibTorch process settings. LibTorch is kept out of this header (and of every header outside
// the nets module) so that other modules compile without its headers.
#include <string>

namespace tograsp::nets {

// Sets LibTorch's intra-op threads (it starts with 1 on these machines) and, once per process,
// its inter-op threads. threads <= 0 means all hardware threads. Returns the count in force.
int set_threads(int threads);
int threads();

// The BLAS library that the process has mapped after a small matrix product, e.g.
// ".../openblas-openmp/libblas.so.3", or "" if none is found. Debian's reference BLAS makes
// LibTorch 20-40x slower; see reference_blas_in_use().
std::string blas_library();
bool reference_blas_in_use();

}  // namespace tograsp::nets
