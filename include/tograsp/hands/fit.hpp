#pragma once
// Our 21-DOF hand fitted to MediaPipe's landmarks: the shape from its world landmarks, scaled
// to our hand's palm (one image cannot tell a small near hand from a large far one), the
// absolute position from the 2-D landmarks and the camera (linear least squares for the
// translation that projects the scaled landmarks onto them), then the hand IK (Ceres) for the
// wrist pose and beta. Camera frame: OpenCV's (x right, y down, z forward), metres.
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/hands/detect.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::hands {

struct HandFit {
  // Our (right) hand model's frame in the camera frame. For a left hand, the model is fitted
  // to the mirror image (camera x negated): the person's hand is that reflection.
  geometry::Pose T_camera_hand = geometry::Pose::Identity();
  hand::Beta beta = hand::Beta::Zero();
  double landmark_scale = 1;  // our palm's size over MediaPipe's metric palm's
  bool mirrored = false;
  double keypoint_error_m = 0;  // mean distance of the fitted keypoints to the 3-D landmarks
  double reprojection_px = 0;   // mean distance of their projections to the 2-D landmarks
};

// Fits `model` to `hand` seen through `camera` (fx, fy, cx, cy in the landmarks' pixels).
// Throws InputError for a camera without positive focal lengths or landmarks that put the hand
// behind the camera.
HandFit fit_hand(const hand::HandModel& model, const Hand& hand, const render::Camera& camera);

// The fitted hand's 21 keypoints (our order) in the camera frame, mirrored back for a left hand.
hand::Keypoints fitted_keypoints(const hand::HandModel& model, const HandFit& fit);

}  // namespace tograsp::hands
