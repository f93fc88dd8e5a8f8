#include "tograsp/robot/pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "tograsp/core/error.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/geometry/symmetry.hpp"

namespace tograsp::robot {

using core::InputError;

GraspOutcome grasp_in_view(const View& view, const GraspRequest& rq,
                           const objects::CategoryRegistry& categories,
                           const grasp::Gripper& gripper, const RobotConfig& robot, const ArmIk* ik,
                           const ScorerFor& scorer_for, const std::string& where) {
  GraspOutcome out;
  std::vector<std::pair<std::string, double>> seconds;
  core::LapTimer timer(seconds);
  out.category = categories.category_of_task(rq.task, rq.category, rq.names.task);
  if (rq.roi && rq.cluster)
    throw InputError(where, rq.names.roi + ", " + rq.names.cluster, "one of them");
  std::optional<geometry::Pose> tag_pose;
  out.found_by = rq.roi ? "roi" : "cluster";
  if (!rq.roi && !rq.cluster) {
    auto tags = detect_tags(view.rgb, view.camera, rq.tag_family, rq.tag_size);
    if (tags.empty()) {
      // A cloud without a tag is the common case of a user's own scene: the cluster is what
      // the user would have asked for next.
      out.found_by = "cluster (no tag visible)";
      spdlog::warn(
          "{}: no visible {} tag: the object is the largest cluster above the table (as "
          "{}; {} BOX gives its box)",
          where, rq.tag_family, rq.names.cluster, rq.names.roi);
    } else {
      refine_tag_pose(tags[0], view);
      out.tag = tags[0];
      tag_pose = tags[0].T_camera_tag;
      out.found_by = "tag";
    }
  }
  timer.lap("tag");
  SegmentOptions so;
  if (rq.tag_box) so.tag_box = *rq.tag_box;
  so.main_axis = geometry::main_axis(categories.get(out.category).symmetry);
  out.segmentation = segment_object(view, tag_pose, rq.roi, so, where);
  if (out.segmentation.touches_border)
    spdlog::warn("{}: the object touches the image's border: part of it may be out of view", where);
  timer.lap("segment");
  const CategoryScorer scorer = scorer_for(out.category);
  timer.lap("load models");
  out.selection = select_grasps(view, out.segmentation, scorer, gripper, robot, ik, rq.candidates);
  out.selection.seconds.insert(out.selection.seconds.begin(), seconds.begin(), seconds.end());
  return out;
}

}  // namespace tograsp::robot
