#pragma once
// Part rules for human grasps (configs/rules.yaml): which parts of a category a hand may touch,
// for the realistic synthetic set and for each task.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/core/config.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::grasp {

inline const std::string kRealistic = "realistic";

struct PartRule {
  std::string name;                         // "realistic" or the task
  std::vector<bool> allowed;                // per category part: may a contact lie on it
  int region_axis = -1;                     // 0, 1, 2 or -1 for none
  double region_from = 0, region_to = 1;    // fractions of the object's extent along the axis
  std::optional<Eigen::Vector3d> approach;  // unit palm-normal direction in the object frame
  double approach_within = M_PI;            // radians

  // Whether a contact at `point` (object frame) on `part` obeys the part and region terms,
  // for an object whose bounding box spans [lo, hi].
  bool allows(int part, const Eigen::Vector3d& point, const Eigen::Vector3d& lo,
              const Eigen::Vector3d& hi) const;
  // Whether a palm normal (hand z-axis, object frame) obeys the approach term.
  bool allows_approach(const Eigen::Vector3d& palm_normal) const;
};

class Rules {
 public:
  static Rules builtin(const objects::CategoryRegistry& categories);
  // Every category with a rule must exist and name its own parts; every task of every
  // category needs a rule. Throws InputError naming the file and key.
  static Rules from_config(const core::Config& config, const objects::CategoryRegistry& categories);

  // The rule for a category and a task ("" or "realistic" for the synthetic set). Throws
  // InputError naming --task if the category has no such task.
  const PartRule& get(const objects::Category& category, const std::string& task) const;

 private:
  std::map<std::pair<std::string, std::string>, PartRule> rules_;
};

}  // namespace tograsp::grasp
