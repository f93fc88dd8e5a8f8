#pragma once
// Rigid transforms and rotations. A pose T_a_b maps points of frame b into frame a.
//
// Euler angles: (roll, pitch, yaw) = rotations about the fixed x, y, z axes applied in that
// order, i.e. R = Rz(yaw) * Ry(pitch) * Rx(roll) (extrinsic XYZ, intrinsic ZYX). Radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

namespace tograsp::geometry {

using Pose = Eigen::Isometry3d;

Pose make_pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

Eigen::Matrix3d rotation_from_euler(const Eigen::Vector3d& roll_pitch_yaw);
// Applies the extraction formulas to any 3x3 matrix (also a reflection, as the symmetric
// orientation error needs). At gimbal lock (|pitch| = 90 deg) roll is set to 0.
Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& m);

// Rotation about coordinate axis 0 (x), 1 (y) or 2 (z) by `angle` radians.
Eigen::Matrix3d axis_rotation(int axis, double angle);

// The rotation nearest to `m` in the Frobenius norm (SVD; det forced to +1).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

// Angle of the relative rotation between two rotations, radians in [0, pi].
double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// A pose as JSON: its 4 x 4 matrix, row by row.
nlohmann::json pose_to_json(const Pose& T);
// A rotation as JSON: its 3 x 3 matrix, row by row (the dataset records' W_H and W_O).
nlohmann::json rotation_to_json(const Eigen::Matrix3d& R);
// Throws InputError naming `where` unless `j` is a 4 x 4 rigid transform (rotation within 1e-4).
Pose pose_from_json(const nlohmann::json& j, const std::string& where);
// `m` as a pose. Throws InputError(where, field) unless it is finite and rigid: an orthonormal
// rotation within 1e-4, determinant +1, last row 0 0 0 1.
Pose rigid_pose(const Eigen::Matrix4d& m, const std::string& where, const std::string& field);

// a - b wrapped to (-pi, pi].
double angle_difference(double a, double b);

}  // namespace tograsp::geometry
