#include "tograsp/robot/pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <tuple>

#include "tograsp/core/error.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/geometry/symmetry.hpp"

namespace tograsp::robot {

using core::InputError;

namespace {

// TOG-T's response on a selection: the mean of its top 5 % task scores.
float task_response(std::vector<float> task) {
  if (task.empty()) return 0;
  const std::size_t k = std::max<std::size_t>(1, task.size() / 20);
  std::partial_sort(task.begin(), task.begin() + static_cast<std::ptrdiff_t>(k), task.end(),
                    std::greater<>());
  double sum = 0;
  for (std::size_t i = 0; i < k; ++i) sum += task[i];
  return static_cast<float>(sum / static_cast<double>(k));
}

// The cluster most like the category for the task (kClusterChoices), into `out`: its
// segmentation and selection, every cluster weighed, and why.
void choose_cluster(GraspOutcome& out, const View& view, SegmentOptions so,
                    const CategoryScorer& scorer, const grasp::Gripper& gripper,
                    const RobotConfig& robot, const ArmIk* ik, const GraspRequest& rq,
                    const objects::CategoryRegistry& categories, const std::string& where) {
  const auto& cat = categories.get(out.category);
  struct Weighed {
    Segmentation seg;
    Selection sel;
    ClusterChoice c;
  };
  std::vector<Weighed> all;
  const int clusters = out.segmentation.clusters, n = std::min(clusters, kClusterChoices);
  for (int r = 0; r < n; ++r) {
    Weighed w;
    if (r == 0) {
      w.seg = std::move(out.segmentation), w.sel = std::move(out.selection);
    } else {
      so.cluster_rank = r;
      w.seg = segment_object(view, {}, {}, so, where);
      w.sel = select_grasps(view, w.seg, scorer, gripper, robot, ik, rq.candidates);
    }
    Eigen::AlignedBox3d box;
    const geometry::Pose T = w.seg.T_camera_object.inverse();
    for (const auto& p : w.seg.points) box.extend(T * p);
    w.c.rank = r, w.c.points = static_cast<int>(w.seg.points.size());
    w.c.length = box.sizes().maxCoeff();
    w.c.plausible_size = w.c.length >= cat.min_length / 2 && w.c.length <= 2 * cat.max_length;
    w.c.touches_border = w.seg.touches_border;
    w.c.response = task_response(w.sel.task);
    w.c.valid = w.sel.counts.valid;
    all.push_back(std::move(w));
  }
  // Plausible sizes first, then off the border, then the response; the largest on ties.
  const auto key = [](const ClusterChoice& c) {
    return std::make_tuple(c.plausible_size, !c.touches_border, c.response, -c.rank);
  };
  std::size_t best = 0;
  for (std::size_t i = 1; i < all.size(); ++i)
    if (key(all[i].c) > key(all[best].c)) best = i;
  all[best].c.chosen = true;
  const auto& b = all[best].c;
  out.choice = fmt::format(
      "cluster {} of {} by size ({} points, {:.2f} m long): TOG-T's response for {} {:.2f}{}",
      b.rank + 1, clusters, b.points, b.length, rq.task, b.response,
      b.rank == 0 ? ", the largest"
                  : fmt::format(" against {:.2f} for the largest", all[0].c.response));
  for (const auto& w : all) out.clusters.push_back(w.c);
  out.segmentation = std::move(all[best].seg);
  out.selection = std::move(all[best].sel);
}

}  // namespace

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
  if (!tag_pose && !rq.roi && out.segmentation.clusters > 1) {
    choose_cluster(out, view, so, scorer, gripper, robot, ik, rq, categories, where);
    timer.lap("clusters");
  }
  out.selection.seconds.insert(out.selection.seconds.begin(), seconds.begin(), seconds.end());
  return out;
}

}  // namespace tograsp::robot
