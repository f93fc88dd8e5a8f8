#pragma once
// Inverse kinematics: the wrist pose, beta and optionally a global scale that best explain 21
// 3-D keypoints (FHB order), by nonlinear least squares (Ceres) within the joint limits. This
// is the paper's H-JP -> H-PC conversion (FHB labels to theta_H and beta).
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/hand_model.hpp"

namespace tograsp::hand {

struct IkOptions {
  bool fit_scale = false;                    // also fit a scale of the whole hand
  double min_scale = 0.75, max_scale = 1.3;  // bounds on that scale
  int max_iterations = 100;
};

struct IkResult {
  geometry::Pose T_frame_hand;  // hand frame -> the keypoints' frame
  Beta beta;                    // within the joint limits
  double scale = 1.0;
  double mean_error = 0;  // metres, mean keypoint distance after the fit
  double max_error = 0;
};

// Throws InputError if a keypoint is not finite or the points are degenerate (collinear).
IkResult fit_keypoints(const HandModel& model, const Keypoints& target,
                       const IkOptions& options = {});

// Keypoints of a posed hand in the frame of T_frame_hand.
Keypoints posed_keypoints(const HandModel& model, const geometry::Pose& T_frame_hand,
                          const Beta& beta, double scale = 1.0);

}  // namespace tograsp::hand
