#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tograsp/nets/runtime.hpp"

namespace tograsp::nets {
namespace {

TEST(Runtime, SetsLibTorchThreads) {
  EXPECT_EQ(set_threads(2), 2);
  EXPECT_EQ(threads(), 2);
  EXPECT_EQ(torch::get_num_threads(), 2);
  EXPECT_EQ(set_threads(1), 1);
}

TEST(Runtime, BlasIsFoundAndComputesCorrectly) {
  const auto a = torch::arange(12, torch::kFloat32).reshape({3, 4});
  const auto b = torch::ones({4, 2});
  const auto c = torch::mm(a, b);
  EXPECT_FLOAT_EQ(c[0][0].item<float>(), 6.0f);
  EXPECT_FLOAT_EQ(c[2][1].item<float>(), 38.0f);
  const std::string lib = blas_library();
  EXPECT_FALSE(lib.empty());
  // scripts/install-deps.sh installs OpenBLAS; the reference BLAS would be 20-40x slower, and
  // ATLAS (which Debian's Ceres links) would take over if it came first in symbol lookup.
  EXPECT_FALSE(slow_blas_in_use()) << lib;
}

}  // namespace
}  // namespace tograsp::nets
