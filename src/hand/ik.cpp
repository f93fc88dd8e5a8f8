#include "tograsp/hand/ik.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <limits>

#include "kinematics.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::hand {

using Eigen::Vector3d;

namespace {

struct KeypointCost {
  const HandModel* model;
  const Keypoints* target;

  template <class T>
  bool operator()(const T* angle_axis, const T* translation, const T* beta, const T* scale,
                  T* residual) const {
    detail::V3<T> kp[kKeypoints];
    detail::keypoints<T>(*model, beta, scale[0], kp);
    for (int k = 0; k < kKeypoints; ++k) {
      const T p[3] = {kp[k].x(), kp[k].y(), kp[k].z()};
      T q[3];
      ceres::AngleAxisRotatePoint(angle_axis, p, q);
      for (int c = 0; c < 3; ++c) residual[3 * k + c] = q[c] + translation[c] - T((*target)[k][c]);
    }
    return true;
  }
};

// A weak pull towards a relaxed posture (1 rad ~ 1 mm) keeps DOFs that the keypoints do not
// determine (e.g. the thumb's axial rotation when it is straight) from drifting.
struct PriorCost {
  template <class T>
  bool operator()(const T* beta, T* residual) const {
    for (int i = 0; i < kJoints; ++i) residual[i] = T(1e-3) * (beta[i] - T(0.2));
    return true;
  }
};

}  // namespace

Keypoints posed_keypoints(const HandModel& model, const geometry::Pose& T_frame_hand,
                          const Beta& beta, double scale) {
  Keypoints kp = model.keypoints(beta, scale);
  for (auto& p : kp) p = T_frame_hand * p;
  return kp;
}

IkResult fit_keypoints(const HandModel& model, const Keypoints& target, const IkOptions& options) {
  for (int k = 0; k < kKeypoints; ++k) {
    if (!target[k].allFinite()) {
      throw core::InputError("hand IK", "keypoint " + keypoint_names()[k], "finite coordinates");
    }
  }
  // Initial wrist pose (and scale) from the wrist and the five bases, which do not move with beta.
  Eigen::Matrix<double, 3, 6> src, dst;
  const Keypoints rest = model.keypoints(Beta::Zero());
  for (int k = 0; k < 6; ++k) src.col(k) = rest[k], dst.col(k) = target[k];
  const Eigen::Matrix<double, 3, 6> centred = dst.colwise() - dst.rowwise().mean();
  Eigen::JacobiSVD<Eigen::Matrix<double, 3, 6>> svd(centred);
  if (svd.singularValues()[1] < 1e-6) {
    throw core::InputError("hand IK", "wrist and MCP keypoints",
                           "points spanning a palm, not a line");
  }
  const Eigen::Matrix4d init = Eigen::umeyama(src, dst, options.fit_scale);
  double scale0 = options.fit_scale ? init.block<3, 3>(0, 0).col(0).norm() : 1.0;
  scale0 = std::min(std::max(scale0, options.min_scale), options.max_scale);
  const Eigen::Matrix3d r0 =
      init.block<3, 3>(0, 0) / (options.fit_scale ? init.block<3, 3>(0, 0).col(0).norm() : 1.0);

  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (double start : {0.2, 0.8}) {
    double aa[3], t[3] = {init(0, 3), init(1, 3), init(2, 3)}, scale = scale0;
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(r0.data()), aa);
    Beta beta = HandModel::clamp(Beta::Constant(start));
    ceres::Problem problem;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<KeypointCost, 3 * kKeypoints, 3, 3, kJoints, 1>(
            new KeypointCost{&model, &target}),
        nullptr, aa, t, beta.data(), &scale);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorCost, kJoints, kJoints>(new PriorCost), nullptr,
        beta.data());
    for (int i = 0; i < kJoints; ++i) {
      problem.SetParameterLowerBound(beta.data(), i, joints()[i].lower);
      problem.SetParameterUpperBound(beta.data(), i, joints()[i].upper);
    }
    if (options.fit_scale) {
      problem.SetParameterLowerBound(&scale, 0, options.min_scale);
      problem.SetParameterUpperBound(&scale, 0, options.max_scale);
    } else {
      problem.SetParameterBlockConstant(&scale);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.final_cost >= best_cost) continue;
    best_cost = summary.final_cost;
    Eigen::Matrix3d r;
    ceres::AngleAxisToRotationMatrix(aa, ceres::ColumnMajorAdapter3x3(r.data()));
    best.T_frame_hand = geometry::make_pose(r, Vector3d(t[0], t[1], t[2]));
    best.beta = HandModel::clamp(beta);
    best.scale = scale;
  }
  const Keypoints fitted = posed_keypoints(model, best.T_frame_hand, best.beta, best.scale);
  best.mean_error = best.max_error = 0;
  for (int k = 0; k < kKeypoints; ++k) {
    const double e = (fitted[k] - target[k]).norm();
    best.mean_error += e / kKeypoints;
    best.max_error = std::max(best.max_error, e);
  }
  return best;
}

}  // namespace tograsp::hand
