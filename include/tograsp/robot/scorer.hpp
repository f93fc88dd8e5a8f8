#pragma once
// What the networks see of a segmented view and how they score grasps on it: the object's
// 50^3 grid, TOG-T and TOG-S loaded from a models folder, and one cache of them shared by the
// CLI, `serve`, the Python module and the benchmark.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tograsp/geometry/voxel.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/robot/segment.hpp"

namespace tograsp::nets {
class TogModel;
}

namespace tograsp::robot {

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

// Models and scorers loaded once and shared: the key is the models folder, the TOG-T folder,
// the gripper and, for scorers, the category and task. Thread-safe; entries are never evicted.
class ScorerCache {
 public:
  // tog_scorer's, loaded on first use. Throws as tog_scorer.
  CategoryScorer scorer(const std::filesystem::path& models, const std::string& category,
                        const std::string& task, const grasp::Gripper& gripper,
                        const std::string& togt = "togt");
  // load_tog_models's, loaded on first use. Throws as load_tog_models.
  TogModels models(const std::filesystem::path& models, const grasp::Gripper& gripper,
                   const std::string& togt = "togt");

 private:
  std::mutex mutex_;
  std::map<std::string, CategoryScorer> scorers_;
  std::map<std::string, TogModels> models_;
};

}  // namespace tograsp::robot
