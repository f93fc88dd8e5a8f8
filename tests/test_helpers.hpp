#pragma once
// Shared test helpers: third-party data lookup, temporary directories, tolerances.
#include <gtest/gtest.h>

#include "tograsp/geometry/mesh.hpp"

#include <Eigen/Core>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace tograsp::testing {

namespace fs = std::filesystem;

// ../shared/data (TOGRASP_DATA, set by CTest); empty when absent, so tests can skip.
inline fs::path shared_data(const std::string& relative) {
  const char* root = std::getenv("TOGRASP_DATA");
  if (!root) return {};
  const fs::path p = fs::path(root) / relative;
  return fs::exists(p) ? p : fs::path{};
}

#define TOGRASP_REQUIRE_DATA(var, relative)                   \
  const auto var = ::tograsp::testing::shared_data(relative); \
  if (var.empty()) GTEST_SKIP() << "../shared/data/" << relative << " absent"

// A fresh directory removed at the end of the test.
// An axis-aligned box centred at the origin, outward (CCW) faces.
inline ::tograsp::geometry::Mesh box_mesh(double sx = 1, double sy = 1, double sz = 1) {
  ::tograsp::geometry::Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * sx, (i & 2 ? 0.5 : -0.5) * sy,
                            (i & 4 ? 0.5 : -0.5) * sz);
  }
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.faces.emplace_back(t[0], t[1], t[2]);
  return m;
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("tograsp-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "-" + std::to_string(std::random_device{}()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline ::testing::AssertionResult near_matrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                              double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shapes differ";
  }
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max abs difference " << err << " > " << tol << "\n"
                                       << a << "\nvs\n"
                                       << b;
}

}  // namespace tograsp::testing
