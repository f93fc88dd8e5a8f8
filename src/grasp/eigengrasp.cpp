#include "tograsp/grasp/eigengrasp.hpp"

#include <Eigen/Eigenvalues>

#include "tograsp/core/error.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::grasp {

using core::InputError;

hand::Beta EigenGrasps::posture(const Eigen::VectorXd& a) const {
  return hand::HandModel::clamp(mean + basis * a);
}

Eigen::VectorXd EigenGrasps::project(const hand::Beta& beta) const {
  return basis.transpose() * (beta - mean);
}

EigenGrasps EigenGrasps::from_postures(const std::vector<hand::Beta>& postures, int k) {
  const int n = static_cast<int>(postures.size());
  if (k < 1 || k >= n) {
    throw InputError(
        "hand.yaml", "eigengrasps " + std::to_string(k),
        "between 1 and the number of postures minus one (" + std::to_string(n - 1) + ")");
  }
  EigenGrasps e;
  for (const auto& p : postures) e.mean += p / n;
  Eigen::Matrix<double, hand::kJoints, hand::kJoints> cov =
      Eigen::Matrix<double, hand::kJoints, hand::kJoints>::Zero();
  for (const auto& p : postures) cov += (p - e.mean) * (p - e.mean).transpose();
  Eigen::SelfAdjointEigenSolver<decltype(cov)> eig(cov);
  e.basis.resize(hand::kJoints, k);
  double kept = 0;
  for (int i = 0; i < k; ++i) {
    e.basis.col(i) = eig.eigenvectors().col(hand::kJoints - 1 - i);
    kept += eig.eigenvalues()[hand::kJoints - 1 - i];
  }
  e.explained_variance = eig.eigenvalues().sum() > 0 ? kept / eig.eigenvalues().sum() : 1.0;
  e.lo = Eigen::VectorXd::Constant(k, 1e9);
  e.hi = Eigen::VectorXd::Constant(k, -1e9);
  for (const auto& p : postures) {
    const Eigen::VectorXd a = e.project(p);
    e.lo = e.lo.cwiseMin(a);
    e.hi = e.hi.cwiseMax(a);
  }
  const Eigen::VectorXd margin = 0.1 * (e.hi - e.lo);
  e.lo -= margin;
  e.hi += margin;
  return e;
}

namespace {

// configs/hand.yaml: unknown keys, postures of the wrong length or outside the limits throw
// InputError naming the file and key.
HandConfig read_hand_config(const core::Config& config) {
  config.check_keys({"hand_length", "eigengrasps", "postures"});
  HandConfig h;
  h.hand_length = config.get<double>("hand_length");
  hand::HandModel check_length(h.hand_length);
  const core::Config postures = config.section("postures");
  for (const auto& name : postures.keys()) {
    const auto deg = postures.get<std::vector<double>>(name);
    if (deg.size() != static_cast<std::size_t>(hand::kJoints)) {
      throw InputError(postures.where(name), "", "21 joint angles in degrees");
    }
    hand::Beta b;
    for (int i = 0; i < hand::kJoints; ++i) b[i] = deg[i] * M_PI / 180;
    hand::HandModel::check(b, postures.where(name));
    h.posture_names.push_back(name);
    h.postures.push_back(b);
  }
  h.eigengrasps = EigenGrasps::from_postures(h.postures, config.get<int>("eigengrasps"));
  return h;
}

}  // namespace

int nearest_posture(const HandConfig& config, const hand::Beta& beta) {
  int best = 0;
  for (std::size_t i = 1; i < config.postures.size(); ++i) {
    if ((config.postures[i] - beta).squaredNorm() < (config.postures[best] - beta).squaredNorm()) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

HandConfig builtin_hand_config() {
  static const HandConfig h =
      read_hand_config(core::Config::parse(builtin_configs::kHand, "<builtin>/hand.yaml"));
  return h;
}

}  // namespace tograsp::grasp
