#pragma once
// Shared test helpers: third-party data lookup, temporary directories, tolerances.
#include <gtest/gtest.h>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/shapes.hpp"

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

// Expects `statement` to throw `type` whose what() contains `substring`.
#define TOGRASP_EXPECT_THROW_MSG(statement, type, substring)                             \
  do {                                                                                   \
    try {                                                                                \
      statement;                                                                         \
      ADD_FAILURE() << #statement " did not throw";                                      \
    } catch (const type& e_) {                                                           \
      EXPECT_NE(std::string(e_.what()).find(substring), std::string::npos) << e_.what(); \
    }                                                                                    \
  } while (0)

// An axis-aligned box centred at the origin, outward (CCW) faces.
inline ::tograsp::geometry::Mesh box_mesh(double sx = 1, double sy = 1, double sz = 1) {
  return ::tograsp::geometry::box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d(sx, sy, sz) / 2);
}

// A fresh directory removed at the end of the test.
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
