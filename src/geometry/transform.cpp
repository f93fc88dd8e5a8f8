#include "tograsp/geometry/transform.hpp"

#include "tograsp/core/error.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace tograsp::geometry {

Pose make_pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Pose p = Pose::Identity();
  p.linear() = rotation;
  p.translation() = translation;
  return p;
}

Eigen::Matrix3d axis_rotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

Eigen::Matrix3d rotation_from_euler(const Eigen::Vector3d& rpy) {
  return axis_rotation(2, rpy.z()) * axis_rotation(1, rpy.y()) * axis_rotation(0, rpy.x());
}

Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& m) {
  const double sp = std::clamp(-m(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  if (std::abs(sp) > 1.0 - 1e-12) {
    return {0.0, pitch, std::atan2(-m(0, 1), m(1, 1))};
  }
  return {std::atan2(m(2, 1), m(2, 2)), pitch, std::atan2(m(1, 0), m(0, 0))};
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

double angle_difference(double a, double b) {
  double d = std::remainder(a - b, 2.0 * M_PI);
  if (d <= -M_PI) d += 2.0 * M_PI;
  return d;
}

namespace {
nlohmann::json rows_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

nlohmann::json pose_to_json(const Pose& T) {
  return rows_json(T.matrix());
}

nlohmann::json rotation_to_json(const Eigen::Matrix3d& R) {
  return rows_json(R);
}

Pose pose_from_json(const nlohmann::json& j, const std::string& where) {
  Eigen::Matrix4d m;
  try {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = j.at(r).at(c).get<double>();
  } catch (const nlohmann::json::exception&) {
    throw core::InputError(where, "pose", "a 4 x 4 matrix of numbers");
  }
  return rigid_pose(m, where, "pose");
}

Pose rigid_pose(const Eigen::Matrix4d& m, const std::string& where, const std::string& field) {
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-4) || R.determinant() < 0 ||
      !m.allFinite() || !(m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9))
    throw core::InputError(where, field,
                           "a rigid transform (orthonormal rotation, last row 0 0 0 1)");
  Pose T = Pose::Identity();
  T.matrix() = m;
  return T;
}

}  // namespace tograsp::geometry
