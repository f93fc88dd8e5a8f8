#pragma once
// What the robot side writes (docs/formats.md "Robot grasps"): grasps.json, grasps.png (the
// view with the segmented object and the top grasps drawn as grippers), regions.png (per
// visible point: the best task score and the best stability of its candidates), object.ply
// (the visible points coloured by task suitability).
#include <filesystem>
#include <optional>
#include <string>

#include "tograsp/grasp/gripper.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/tag.hpp"

namespace tograsp::robot {

// The figure of docs/tog.md: `mesh` (object frame) with the gripper of g, open, seen from its
// side (along y) and from three-quarters; p, n, the closing axis x at roll omega, the approach
// z and the TCP = p + s n marked. BGR, 2 size x size tiles side by side.
cv::Mat gripper_figure(const geometry::Mesh& mesh, const grasp::SurfaceGrasp& g,
                       const grasp::Gripper& gripper, int size = 480);

struct GraspRun {
  std::string category, task, source;  // source: the input files, for the JSON
  std::string found_by;                // GraspOutcome::found_by
  std::optional<TagDetection> tag;
  std::vector<ClusterChoice> clusters;  // GraspOutcome::clusters and choice
  std::string choice;
};

// Writes the four files into `dir` (each atomically) and returns a Markdown summary (counts
// per filter, the top grasps, seconds per stage).
std::string write_selection(const std::filesystem::path& dir, const View& view,
                            const Segmentation& segmentation, const Selection& selection,
                            const grasp::Gripper& gripper, const GraspRun& run);

}  // namespace tograsp::robot
