#pragma once
// A minimal parallel loop over indices for the embarrassingly parallel stages.
#include <cstddef>
#include <functional>
#include <utility>

namespace tograsp::core {

// Number of worker threads to use: `requested` if > 0, else all hardware threads.
int resolve_threads(int requested);

// Process-wide default used by parallel_for when threads == 0; set from the CLI's --threads.
void set_default_threads(int threads);
int default_threads();

// Runs body(i) for i in [0, n) on up to `threads` threads (0: the default). Indices are
// handed out dynamically; the first exception thrown by a body is rethrown after all stop.
void parallel_for(std::size_t n, const std::function<void(std::size_t)>& body, int threads = 0);

// Share k of n items split into `parts` near-equal consecutive shares: [n k / parts,
// n (k + 1) / parts). Data-parallel ranks take their part of each global batch this way.
std::pair<std::size_t, std::size_t> share(std::size_t n, std::size_t parts, std::size_t k);

}  // namespace tograsp::core
