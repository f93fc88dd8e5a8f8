#pragma once
// From a segmented view to ranked gripper grasps (paper Sec. III-B "Inference"): the object's
// 50^3 grid, candidates g = (n, omega, s) on its visible points, TOG-T and TOG-S scores, and
// the filters a robot needs: valid (stability >= 0.5 and task-suitable), free of the scene and
// the table, reachable (approach cone, workspace, inverse kinematics with a URDF). Ranked by
// task score x stability.
#include <string>
#include <vector>

#include "tograsp/grasp/gripper.hpp"
#include "tograsp/robot/arm.hpp"
#include "tograsp/robot/scorer.hpp"
#include "tograsp/robot/segment.hpp"

namespace tograsp::robot {

struct CandidateOptions {
  int points = 300;                    // surface points drawn from the visible points
  int rolls = grasp::kCandidateRolls;  // over half a turn, from -90 degrees
  std::vector<double> offsets = grasp::kCandidateOffsets;  // TCP offsets s along n (m)
  double min_task = 0.5, min_stability = 0.5;  // valid: both scores at least these (paper: 0.5)
  // When no candidate is valid: rank the task-suitable ones free of collisions by the same
  // product, TOG-S's threshold ignored (Selection::fallback tells).
  bool fallback = false;
  // TOG-T as a gate only: the valid ones ranked by stability alone (RankedGrasp::score), not by
  // the product (the paper), when TOG-T's scores are not comparable across candidates.
  bool gate = false;
  // The product ranks by TOG-S's output turned back into a probability at the labels' balance:
  // its odds divided by this weight (nets::prior_corrected). 0: the scorer's own
  // (CategoryScorer::stability_weight, the weight its TOG-S was trained with); 1: the output as
  // it is. The thresholds read the output as it is.
  double stability_weight = 0;
  // The open gripper's lowest corner above the table, m. Half a millimetre: the pads touch 3.75 mm
  // behind the fingertips (sim::LiftTrial), an 8 mm handle lying flat is widest 4 mm up.
  double clearance = 0.0005;
  double table_points = 0.004;  // scene points lower than this are the table's, not obstacles
  // Thin parts lying on the table: where every fixed offset hits the table, a candidate also
  // approaching along the table's normal with the open gripper's lowest corner just above the
  // clearance (select.cpp, add_table_offsets).
  bool table_offsets = true;
  int top_k = 5;
  std::uint64_t seed = 1;
};

struct RankedGrasp {
  grasp::SurfaceGrasp g;  // object frame
  geometry::Pose T_camera_gripper, T_object_gripper, T_base_gripper;
  double opening = 0;  // the width the fingers close to on the visible points, m
  // score: task x stability (stability alone when gated; prior-corrected: stability_weight)
  float task = 0, stability = 0, score = 0;
  std::vector<double> joints;  // the IK solution, when a URDF was given
};

struct Selection {
  ObjectGrid object;
  std::vector<grasp::SurfaceGrasp> candidates;  // object frame
  std::vector<int> candidate_point;             // index into object.points of each candidate
  std::vector<float> task, stability;           // one per candidate
  std::vector<RankedGrasp> top;                 // best first
  bool fallback = false;  // `top` is the fallback's: no candidate passed both thresholds
  // Candidates removed at each filter, in this order (each counted once); inverse kinematics
  // is tried in rank order only until top_k pass, so `valid` counts the untried as valid.
  struct Counts {
    int candidates = 0, unstable = 0, unsuitable = 0, collision = 0, outside_cone = 0,
        outside_workspace = 0, no_ik = 0, valid = 0;
    // Each count with its name (grasps.json's), in this order.
    std::vector<std::pair<std::string, int>> named() const;
  } counts;
  std::vector<std::pair<std::string, double>> seconds;  // per stage
};

// Throws InputError if the segmentation has no points or for a stability weight (options' or
// the scorer's) below 1. `view` gives the scene points the gripper must not touch; `ik` may be
// null.
Selection select_grasps(const View& view, const Segmentation& segmentation,
                        const CategoryScorer& scorer, const grasp::Gripper& gripper,
                        const RobotConfig& robot, const ArmIk* ik, const CandidateOptions& options);

}  // namespace tograsp::robot
