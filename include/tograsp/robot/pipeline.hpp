#pragma once
// The robot side on one view, as `tograsp grasp`, `tograsp serve` and the Python module run it:
// the object found (a tag, a camera-frame box, or the largest cluster), segmented, scored and
// its grasps selected (docs/robot.md).
#include <functional>
#include <optional>
#include <string>

#include "tograsp/objects/category.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/tag.hpp"

namespace tograsp::robot {

struct GraspRequest {
  std::string task, category;  // category empty: the only category that has the task
  std::optional<Box> roi;      // the object's box in the camera frame (m): no tag
  bool cluster = false;        // no tag, no box: the largest cluster above the table
  std::string tag_family = "tag36h11";
  double tag_size = 0.06;      // the tag's black square, m
  std::optional<Box> tag_box;  // where the object stands in the tag frame (default: segment's)
  CandidateOptions candidates;
  // How the caller spells task, roi and cluster, for the messages (the CLI's options here).
  struct Names {
    std::string task = "--task", roi = "--roi", cluster = "--cluster";
  } names;
};

struct GraspOutcome {
  std::string category;
  // How the object was found: "tag", "roi", "cluster", or "cluster (no tag visible)" when a tag
  // was looked for and none was seen.
  std::string found_by;
  std::optional<TagDetection> tag;
  Segmentation segmentation;
  Selection selection;  // seconds: tag, segment, load models, then select_grasps' stages
  // Found as a cluster among others: each weighed (up to kClusterChoices, by size), and why
  // the chosen one.
  std::vector<ClusterChoice> clusters;
  std::string choice;
};

// Without a tag or box the object is the cluster most like the task's category: among the
// largest few of plausible size (the visible length within [min / 2, 2 max] of the category's)
// and off the image's border when one is, the one with the highest TOG-T response (its top 5 %
// task scores: the task's part is there), not merely the largest.
inline constexpr int kClusterChoices = 4;

// The scorer for a category (the models' loading, tog_scorer, or a cache of them).
using ScorerFor = std::function<CategoryScorer(const std::string& category)>;

// Every input is checked before `scorer_for` is called (the slowest step). Without a roi or
// cluster and no tag visible, the largest cluster is taken, with a warning (found_by says so).
// Throws InputError naming `where` for an unknown task or category, both a roi and cluster,
// and as segment_object and select_grasps.
GraspOutcome grasp_in_view(const View& view, const GraspRequest& request,
                           const objects::CategoryRegistry& categories,
                           const grasp::Gripper& gripper, const RobotConfig& robot, const ArmIk* ik,
                           const ScorerFor& scorer_for, const std::string& where);

}  // namespace tograsp::robot
