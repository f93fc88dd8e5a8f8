#pragma once
// From a segmented view to ranked gripper grasps (paper Sec. III-B "Inference"): the object's
// 50^3 grid, candidates g = (n, omega, s) on its visible points, TOG-T and TOG-S scores, and
// the filters a robot needs: valid (stability >= 0.5 and task-suitable), free of the scene and
// the table, reachable (approach cone, workspace, inverse kinematics with a URDF). Ranked by
// task score x stability.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/robot/segment.hpp"

namespace tograsp::nets {
class TogModel;
}

namespace tograsp::robot {

// Where the robot is and what it can reach (configs/robot.yaml). Without a file: the base is
// the camera, grasps approach within 80 degrees of the viewing direction, no workspace limit.
struct RobotConfig {
  geometry::Pose T_base_camera = geometry::Pose::Identity();
  Box workspace{Eigen::Vector3d::Constant(-1e9), Eigen::Vector3d::Constant(1e9)};  // TCP, base
  Eigen::Vector3d approach_axis = Eigen::Vector3d::UnitZ();  // base frame, unit
  double approach_cone_deg = 80;
  std::filesystem::path urdf;  // empty: no inverse kinematics
  std::string base_link, tip_link;
  geometry::Pose T_tip_tcp = geometry::Pose::Identity();

  // Keys T_base_camera (16 numbers, row-major), workspace (6: min then max), approach_axis,
  // approach_cone_deg, urdf (relative to the file), base_link, tip_link, T_tip_tcp. Throws
  // InputError naming the file and key; loads the URDF to check the chain.
  static RobotConfig load(const std::filesystem::path& yaml);
};

// Inverse kinematics of a URDF chain with KDL (kdl_parser, Levenberg-Marquardt from several
// starts, joint limits enforced).
class ArmIk {
 public:
  // Throws InputError naming the file for an unreadable URDF or a missing link / chain.
  ArmIk(const std::filesystem::path& urdf, const std::string& base, const std::string& tip);
  ~ArmIk();
  ArmIk(const ArmIk&) = delete;
  ArmIk& operator=(const ArmIk&) = delete;
  int joints() const;
  // True when some joint vector within the limits puts the tip at T_base_tip (1 mm, 1 degree);
  // fills `q` with it. Thread-safe.
  bool solve(const geometry::Pose& T_base_tip, std::vector<double>* q = nullptr) const;
  geometry::Pose forward(const std::vector<double>& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The object as the networks see it, in its canonical frame: the visible points completed
// behind themselves along the camera rays, each slice of the object across the view taken as
// an elliptic section as deep as it is wide (never below the table, or the rest it lies on:
// Segmentation::rest_height), scaled into a 50^3 grid as the paper does.
struct ObjectGrid {
  geometry::VoxelGrid grid;
  std::vector<Eigen::Vector3d> points, normals;  // the visible points, object frame
};
ObjectGrid object_grid(const Segmentation& segmentation);

// Task and stability probabilities of grasps (object frame) on a grid.
using Scorer = std::function<void(const geometry::VoxelGrid& grid,
                                  const std::vector<grasp::SurfaceGrasp>& grasps,
                                  std::vector<float>& task, std::vector<float>& stability)>;
// A scorer and the weight its TOG-S gave positives in training, which multiplied its odds and
// which the ranking divides out (CandidateOptions::stability_weight); 1 for a bare Scorer.
struct CategoryScorer {
  CategoryScorer() = default;
  CategoryScorer(Scorer s, double weight = 1) : scorer(std::move(s)), stability_weight(weight) {}
  Scorer scorer;
  double stability_weight = 1;
};
// <models>/<togt> (a TOG-T) and the TOG-S of `gripper` (<models>/togs, or togs-<name>:
// Gripper::folder). Throws InputError for missing models, models of the wrong kinds, or a
// TOG-S made for another gripper.
struct TogModels {
  std::shared_ptr<const nets::TogModel> togt, togs;
};
TogModels load_tog_models(const std::filesystem::path& models, const grasp::Gripper& gripper,
                          const std::string& togt = "togt");

// Task and stability probabilities from those models for `task` on a `category` object: the
// grid encoded once, the grasps in batches. The gripper is symmetric under a turn by pi: TOG-S
// is the mean over omega and omega + pi; TOG-T, trained on human grasps (s the palm's offset,
// the roll the thumb's side), the best over both rolls at palm offsets -2, 0, 2 cm. Throws as
// load_tog_models, or InputError for a task the category does not have. With the weight the
// TOG-S was trained with (nets::TogModel::positive_weight).
CategoryScorer tog_scorer(const std::filesystem::path& models, const std::string& category,
                          const std::string& task,
                          const grasp::Gripper& gripper = grasp::Gripper::builtin(),
                          const std::string& togt = "togt");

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
