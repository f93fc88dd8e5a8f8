#include "tograsp/geometry/symmetry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/transform.hpp"

namespace tograsp::geometry {

Symmetry parse_symmetry(const std::string& kind, const std::string& axis,
                        const std::string& where) {
  Symmetry s;
  if (kind == "axial") {
    s.kind = Symmetry::Kind::kAxial;
  } else if (kind == "reflection") {
    s.kind = Symmetry::Kind::kReflection;
  } else {
    throw core::InputError(where, "symmetry type '" + kind + "'", "axial or reflection");
  }
  if (axis == "x" || axis == "y" || axis == "z") {
    s.axis = axis[0] - 'x';
  } else {
    throw core::InputError(where, "symmetry axis '" + axis + "'", "x, y or z");
  }
  return s;
}

Eigen::VectorXd orientation_representation(const Eigen::Matrix3d& w, const Symmetry& s) {
  if (s.kind == Symmetry::Kind::kAxial) return w.col(s.axis);
  const int i = (s.axis + 1) % 3, j = (s.axis + 2) % 3;
  const int first = std::min(i, j), second = std::max(i, j);
  const Eigen::Vector3d um = w.col(s.axis);
  const Eigen::Matrix3d outer = um * um.transpose();
  Eigen::VectorXd r(15);
  r << w.col(first), w.col(second),
      Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Eigen::Matrix3d(outer.transpose()).data());
  return r;
}

namespace {

// Matrices with the same R_O as `w`: w * Rot_a(phi) for `samples` angles (axial), or
// {w, w * F_m} with F_m the reflection of axis m (reflection; the second has det -1).
std::vector<Eigen::Matrix3d> equivalent_orientations(const Eigen::Matrix3d& w, const Symmetry& s,
                                                     int samples = 360) {
  if (s.kind == Symmetry::Kind::kReflection) {
    Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
    f(s.axis, s.axis) = -1.0;
    return {w, w * f};
  }
  std::vector<Eigen::Matrix3d> out;
  for (int k = 0; k < samples; ++k) {
    out.push_back(w * axis_rotation(s.axis, 2.0 * M_PI * k / samples));
  }
  return out;
}

}  // namespace

double euler_mae_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Vector3d ea = euler_from_rotation(a), eb = euler_from_rotation(b);
  double sum = 0;
  for (int k = 0; k < 3; ++k) sum += std::abs(angle_difference(ea[k], eb[k]));
  return sum / 3.0 * 180.0 / M_PI;
}

int main_axis(const Symmetry& s) {
  return s.kind == Symmetry::Kind::kAxial ? s.axis : (s.axis == 0 ? 1 : 0);
}

bool reversed_main_axis(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                        const Symmetry& s) {
  const int a = main_axis(s);
  return predicted.col(a).dot(truth.col(a)) < 0;
}

double main_axis_angle_deg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                           const Symmetry& s) {
  const int a = main_axis(s);
  return std::acos(std::clamp(predicted.col(a).dot(truth.col(a)), -1.0, 1.0)) * 180 / M_PI;
}

std::vector<Eigen::Matrix3d> end_turns(const Symmetry& s) {
  std::vector<Eigen::Matrix3d> out = {Eigen::Matrix3d::Identity()};
  const int a = main_axis(s);
  for (int b = 0; b < 3; ++b) {
    if (b == a) continue;
    out.push_back(axis_rotation(b, M_PI));
    if (s.kind == Symmetry::Kind::kAxial) break;
  }
  return out;
}

Eigen::Matrix3d upright_end_turn(const Symmetry& s) {
  const int a = main_axis(s);
  return axis_rotation(s.kind == Symmetry::Kind::kAxial ? (a + 1) % 3 : 3 - a - s.axis, M_PI);
}

double orientation_error_deg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                             const Symmetry& s) {
  if (s.kind == Symmetry::Kind::kReflection) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& m : equivalent_orientations(predicted, s)) {
      best = std::min(best, euler_mae_deg(m, truth));
    }
    return best;
  }
  auto error_at = [&](double phi) {
    return euler_mae_deg(predicted * axis_rotation(s.axis, phi), truth);
  };
  const int samples = 360;
  const double step = 2.0 * M_PI / samples;
  int best_k = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < samples; ++k) {
    const double e = error_at(k * step);
    if (e < best) best = e, best_k = k;
  }
  // The Euler MAE is piecewise smooth in phi; refine inside the best bracket.
  double lo = (best_k - 1) * step, hi = (best_k + 1) * step;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = error_at(x1), f2 = error_at(x2);
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = error_at(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = error_at(x2);
    }
  }
  return std::min({best, f1, f2});
}

}  // namespace tograsp::geometry
