#pragma once
// Mined grasps against the activity set's ground truth (docs/mining.md): does the contact lie
// on the task's part of the true mesh, and how far is g from the true grasp on the true mesh,
// up to the category's symmetry.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tograsp/grasp/representation.hpp"
#include "tograsp/grasp/rules.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::mine {

struct PairEvaluation {
  std::string category, task;
  int images = 0;          // labelled images of this pair in the ground truth
  int mined = 0;           // of those, mined (any detected category)
  int wrong_category = 0;  // mined with another category than the true one
  int on_part = 0;         // contact on the task's part (and region) of the true mesh
  double part_area = 0;    // mean fraction of the true meshes' area on that part: chance level
  // Means over mined grasps of the right category: contact position (mm), normal (deg), roll
  // (deg, hand x axes compared in the plane normal to the true n), offset (mm).
  double position_mm = 0, normal_deg = 0, roll_deg = 0, offset_mm = 0;
};

struct GraspError {
  double position = 0, normal = 0, roll = 0, offset = 0;  // metres and radians
};

// The error of a mined g (with its hand x axis, object frame) against the true one, after the
// symmetry transform of `symmetry` that brings the mined contact nearest the true contact.
GraspError grasp_error(const grasp::SurfaceGrasp& mined, const Eigen::Vector3d& mined_x,
                       const grasp::SurfaceGrasp& truth, const Eigen::Vector3d& truth_x,
                       const geometry::Symmetry& symmetry);

// Per (category, task) of the truth, in registry order, then "all" / "all". `mined_dir`: the
// output of mine() (grasps/ and rejected.jsonl); `truth`: the set's ground_truth.jsonl. Throws
// InputError for missing or malformed files and for meshes the library lacks.
std::vector<PairEvaluation> evaluate_mining(const std::filesystem::path& mined_dir,
                                            const std::filesystem::path& truth,
                                            const std::filesystem::path& library,
                                            const objects::CategoryRegistry& categories,
                                            const grasp::Rules& rules);

// The table of evaluate_mining, Markdown.
std::string evaluation_markdown(const std::vector<PairEvaluation>& rows);

}  // namespace tograsp::mine
