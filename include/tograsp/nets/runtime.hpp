#pragma once
// LibTorch process settings. LibTorch is kept out of this header (and of every header outside
// the nets module) so that other modules compile without its headers.
#include <string>

namespace tograsp::nets {

// Sets LibTorch's intra-op threads (it starts with 1 on these machines) and, once per process,
// its inter-op threads. threads <= 0 means all hardware threads. Returns the count in force.
// Once per process it also makes glibc keep freed blocks of up to 32 MiB on its heap: LibTorch's
// per-step activations were otherwise mapped and unmapped at every step, and the page faults
// made HOPS training 1.5x slower (bench_hops, BM_HopsTrainStep).
int set_threads(int threads);
int threads();

// The library whose sgemm_ LibTorch's calls bind to, e.g. ".../openblas-openmp/libblas.so.3",
// or "" if none is found.
std::string blas_library();
// True for Debian's reference BLAS or ATLAS, which make LibTorch many times slower (20-40x for
// the reference), or no BLAS at all.
bool slow_blas_in_use();

}  // namespace tograsp::nets
