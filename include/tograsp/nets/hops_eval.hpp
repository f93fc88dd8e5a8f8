#pragma once
// The paper's HOPS metrics (Sec. V-A1) and their evaluation on a dataset's test split.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tograsp/hand/hand_model.hpp"
#include "tograsp/nets/hops_options.hpp"

namespace tograsp::nets {

// Mean root-relative end-point error in millimetres (HP error): both keypoint sets are moved
// so that their wrists coincide, then the mean distance over the 21 joints.
double hp_error_mm(const hand::Keypoints& predicted, const hand::Keypoints& truth);
// Mean absolute joint-angle error in degrees.
double joint_mae_deg(const hand::Beta& predicted, const hand::Beta& truth);
// Mean absolute position error over x, y, z in millimetres.
double position_mae_mm(const Eigen::Vector3d& predicted, const Eigen::Vector3d& truth);

struct HandMetrics {
  double position_mm = 0, orientation_deg = 0, joint_mae_deg = 0, hp_error_mm = 0;
};

struct HopsMetrics {
  int samples = 0;
  double object_position_mm = 0, object_orientation_deg = 0, shape_f1 = 0;
  double object_reversed = 0;       // share turned end for end (geometry::reversed_main_axis)
  HandMetrics hand;                 // refined with the object (the paper's "with O")
  HandMetrics hand_without_object;  // the initial estimate
};

struct HopsEvalOptions {
  std::filesystem::path model, data;
  std::string split = "test";
  bool true_hand = false;  // see HopsPredictor::predict
  // Meshes to retrieve from; empty: the dataset's library. It must hold the samples' own meshes
  // (a superset, e.g. more objects generated with the same seed).
  std::filesystem::path library;
  double retrieval_temperature = kRetrievalTemperature;  // see HopsPredictor
};

// Runs HopsPredictor over the split and averages the metrics per category ("all" for
// everything). With `samples`, also one JSON line per sample (its errors, the main axes' angle,
// the object crop's side, both rotations), for error distributions. Throws InputError for a
// missing or mismatched model, dataset or library.
std::map<std::string, HopsMetrics> evaluate_hops(const HopsEvalOptions& options,
                                                 std::string* samples = nullptr);

}  // namespace tograsp::nets
