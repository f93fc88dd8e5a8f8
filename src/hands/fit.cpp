#include "tograsp/hands/fit.hpp"

#include <Eigen/Dense>

#include "tograsp/core/error.hpp"
#include "tograsp/hand/ik.hpp"

namespace tograsp::hands {

hand::Keypoints fitted_keypoints(const hand::HandModel& model, const HandFit& fit) {
  hand::Keypoints k = hand::posed_keypoints(model, fit.T_camera_hand, fit.beta);
  if (fit.mirrored)
    for (auto& p : k) p.x() = -p.x();
  return k;
}

HandFit fit_hand(const hand::HandModel& model, const Hand& h, const render::Camera& camera) {
  if (!(camera.fx > 0 && camera.fy > 0))
    throw core::InputError("camera", "fx, fy", "positive focal lengths");
  // One image does not tell a small near hand from a large far one, and MediaPipe's metric
  // palm varies from image to image (5-10 cm wrist to middle knuckle on the same person): its
  // landmarks are scaled so that the palm's rigid lengths (wrist to each knuckle, index to
  // little knuckle) are those of our hand, which then fixes the depth.
  const hand::Keypoints rest = model.keypoints(hand::Beta::Zero());
  double dot = 0, sq = 0;
  for (const auto& [a, b] : {std::pair{0, 5}, {0, 9}, {0, 13}, {0, 17}, {5, 17}}) {
    const double theirs = (h.world[a] - h.world[b]).norm();
    dot += theirs * (rest[kFhbOfLandmark[a]] - rest[kFhbOfLandmark[b]]).norm();
    sq += theirs * theirs;
  }
  if (!(sq > 0)) throw core::InputError("hand landmarks", "world", "a palm of non-zero size");
  HandFit fit;
  fit.landmark_scale = dot / sq;
  std::array<Eigen::Vector3d, 21> world;
  for (int k = 0; k < 21; ++k) world[k] = fit.landmark_scale * h.world[k];
  // u = fx (X + tx) / (Z + tz) + cx is linear in t once multiplied out:
  // fx tx - (u - cx) tz = (u - cx) Z - fx X, and the same for v.
  Eigen::Matrix<double, 2 * 21, 3> a = Eigen::Matrix<double, 2 * 21, 3>::Zero();
  Eigen::Matrix<double, 2 * 21, 1> b;
  for (int k = 0; k < 21; ++k) {
    const Eigen::Vector3d& w = world[k];
    const double du = h.landmarks[k].x() - camera.cx, dv = h.landmarks[k].y() - camera.cy;
    a.row(2 * k) << camera.fx, 0, -du;
    b(2 * k) = du * w.z() - camera.fx * w.x();
    a.row(2 * k + 1) << 0, camera.fy, -dv;
    b(2 * k + 1) = dv * w.z() - camera.fy * w.y();
  }
  const Eigen::Vector3d t = a.colPivHouseholderQr().solve(b);
  fit.mirrored = !h.right;
  const Eigen::Vector3d flip(fit.mirrored ? -1 : 1, 1, 1);
  hand::Keypoints target;
  for (int k = 0; k < 21; ++k) {
    const Eigen::Vector3d p = world[k] + t;
    if (!(p.z() > 0))
      throw core::InputError("hand landmarks", "depth", "a hand in front of the camera");
    target[kFhbOfLandmark[k]] = p.cwiseProduct(flip);
  }
  const hand::IkResult ik = hand::fit_keypoints(model, target);
  fit.T_camera_hand = ik.T_frame_hand;
  fit.beta = ik.beta;
  fit.keypoint_error_m = ik.mean_error;
  const hand::Keypoints posed = fitted_keypoints(model, fit);
  for (int k = 0; k < 21; ++k)
    fit.reprojection_px +=
        (camera.project(posed[kFhbOfLandmark[k]]) - h.landmarks[k].head<2>()).norm() / 21;
  return fit;
}

}  // namespace tograsp::hands
