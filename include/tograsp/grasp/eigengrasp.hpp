#pragma once
// EigenGrasps (Ciocarlie & Allen): a low-dimensional posture subspace beta = mean + E a, here
// the principal components of canonical human grasp postures (configs/hand.yaml).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "tograsp/core/config.hpp"
#include "tograsp/hand/hand_model.hpp"

namespace tograsp::grasp {

struct EigenGrasps {
  hand::Beta mean = hand::Beta::Zero();
  Eigen::Matrix<double, hand::kJoints, Eigen::Dynamic> basis;  // orthonormal columns
  Eigen::VectorXd lo, hi;         // amplitude ranges spanned by the postures, with a margin
  double explained_variance = 0;  // fraction of the postures' variance the basis keeps

  int size() const { return static_cast<int>(basis.cols()); }
  // The posture for amplitudes `a`, clamped to the joint limits.
  hand::Beta posture(const Eigen::VectorXd& a) const;
  Eigen::VectorXd project(const hand::Beta& beta) const;

  // PCA over postures (radians); throws InputError unless 1 <= k < number of postures.
  static EigenGrasps from_postures(const std::vector<hand::Beta>& postures, int k);
};

struct HandConfig {
  double hand_length = 0.19;
  std::vector<std::string> posture_names;
  std::vector<hand::Beta> postures;  // radians, within the joint limits
  EigenGrasps eigengrasps;
};

// Index of the canonical posture nearest to beta (L2 over the joint angles): a grasp-type
// label in the manner of GUN-71's, over our taxonomy postures.
int nearest_posture(const HandConfig& config, const hand::Beta& beta);

HandConfig builtin_hand_config();

}  // namespace tograsp::grasp
