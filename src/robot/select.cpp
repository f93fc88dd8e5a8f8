#include "tograsp/robot/select.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/nets/tog.hpp"

namespace tograsp::robot {

namespace fs = std::filesystem;
using core::InputError;
using Eigen::Vector3d;

namespace {

// The height above the table (camera frame, n.x + d) of the lowest corner of `boxes` at T.
double lowest_corner(const Eigen::Vector4d& table, const geometry::Pose& T_camera_gripper,
                     const std::vector<grasp::Gripper::Box>& boxes) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& b : boxes)
    for (int c = 0; c < 8; ++c)
      lowest = std::min(lowest, table.head<3>().dot(T_camera_gripper * b.corner(c)) + table[3]);
  return lowest;
}

// A part thinner than the pads lying on the table (an 8 mm handle): every fixed offset puts the
// fingertips through the table, and a tilted approach squeezes a round section out from above.
// So each (point, roll) whose normal rises from the table also gets a grasp approaching along
// the table's normal, at the offset that lowers the open gripper's lowest corner to the
// clearance plus kMargin, when all fixed offsets go lower and the fingertips still reach
// kPadReach past the point.
void add_table_offsets(const Segmentation& seg, const grasp::Gripper& gripper,
                       const std::vector<grasp::Gripper::Box>& boxes, const CandidateOptions& opt,
                       Selection& s) {
  constexpr double kPadReach = 0.002, kMargin = 0.0002, kMinRise = 0.5;  // rise: cos 60 deg
  const double highest = *std::max_element(opt.offsets.begin(), opt.offsets.end());
  const double deepest = gripper.pad_depth / 2 - kPadReach;
  const Vector3d up_object = seg.T_camera_object.linear().transpose() * seg.table.head<3>();
  const std::size_t n = s.candidates.size();
  for (std::size_t k = 0; k < n; ++k) {
    grasp::SurfaceGrasp g = s.candidates[k];
    if (g.offset != highest || up_object.dot(g.normal) < kMinRise) continue;  // one per roll
    g.normal = up_object;
    const double lowest =
        lowest_corner(seg.table, seg.T_camera_object * grasp::gripper_pose(g), boxes);
    const double offset = g.offset + opt.clearance + kMargin - lowest;
    if (offset <= highest || offset > deepest) continue;
    g.offset = offset;
    s.candidates.push_back(g);
    s.candidate_point.push_back(s.candidate_point[k]);
  }
}

}  // namespace

std::vector<std::pair<std::string, int>> Selection::Counts::named() const {
  return {{"candidates", candidates},
          {"unstable", unstable},
          {"unsuitable", unsuitable},
          {"collision", collision},
          {"outside_cone", outside_cone},
          {"outside_workspace", outside_workspace},
          {"no_ik", no_ik},
          {"valid", valid}};
}

Selection select_grasps(const View& view, const Segmentation& seg, const CategoryScorer& scorer,
                        const grasp::Gripper& gripper, const RobotConfig& robot, const ArmIk* ik,
                        const CandidateOptions& opt) {
  const double stability_weight =
      opt.stability_weight != 0 ? opt.stability_weight : scorer.stability_weight;
  if (!(stability_weight >= 1))
    throw InputError("--stability-weight", std::to_string(stability_weight),
                     "1 or more (0: the TOG-S's own)");
  Selection s;
  core::LapTimer timer(s.seconds);
  s.object = object_grid(seg);
  timer.lap("grid");

  // Candidates: drawn points x rolls x offsets.
  core::Rng rng(opt.seed);
  const int n = static_cast<int>(s.object.points.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  rng.shuffle(order);
  order.resize(static_cast<std::size_t>(std::min(n, opt.points)));
  for (const int i : order)
    for (int r = 0; r < opt.rolls; ++r)
      for (const double off : opt.offsets) {
        grasp::SurfaceGrasp g;
        g.point = s.object.points[i];
        g.normal = s.object.normals[i];
        // Half a turn: the gripper is the same turned by pi about its approach.
        g.roll = grasp::candidate_roll(r, opt.rolls);
        g.offset = off;
        s.candidates.push_back(g);
        s.candidate_point.push_back(i);
      }
  const auto boxes = gripper.boxes(gripper.max_opening);
  if (seg.has_table && opt.table_offsets) add_table_offsets(seg, gripper, boxes, opt, s);
  s.counts.candidates = static_cast<int>(s.candidates.size());
  timer.lap("candidates");
  scorer.scorer(s.object.grid, s.candidates, s.task, s.stability);
  if (s.task.size() != s.candidates.size() || s.stability.size() != s.candidates.size())
    throw core::Error("grasp scorer: one task and one stability score per candidate expected");
  timer.lap("scoring");

  // The scene the open gripper must miss: every point off the table near the object.
  Eigen::AlignedBox3d near;
  for (const auto& p : seg.points) near.extend(p);
  near.min().array() -= 0.15, near.max().array() += 0.15;
  std::vector<Vector3d> scene;
  for (int r = 0; r < view.points.rows; r += 2)
    for (int c = 0; c < view.points.cols; c += 2) {
      const auto& q = view.points.at<cv::Vec3f>(r, c);
      const Vector3d p(q[0], q[1], q[2]);
      if (!p.allFinite() || !near.contains(p)) continue;
      if (seg.has_table && seg.table.head<3>().dot(p) + seg.table[3] < opt.table_points) continue;
      scene.push_back(p);
    }
  const double cos_cone = std::cos(robot.approach_cone_deg * M_PI / 180);

  enum Verdict : int { kUnstable, kUnsuitable, kCollision, kCone, kWorkspace, kIk, kValid };
  std::vector<int> verdict(s.candidates.size());
  std::vector<RankedGrasp> ranked(s.candidates.size());
  const auto judge = [&](std::size_t i, double min_stability) {
    auto& v = verdict[i];
    if (s.stability[i] < min_stability) return void(v = kUnstable);
    if (s.task[i] < opt.min_task) return void(v = kUnsuitable);
    RankedGrasp& g = ranked[i];
    g.g = s.candidates[i];
    g.T_object_gripper = grasp::gripper_pose(g.g);
    g.T_camera_gripper = seg.T_camera_object * g.T_object_gripper;
    const geometry::Pose T_gripper_camera = g.T_camera_gripper.inverse();
    // The table: no corner of the open gripper below the clearance.
    if (seg.has_table && lowest_corner(seg.table, g.T_camera_gripper, boxes) < opt.clearance)
      return void(v = kCollision);
    double reach = 0;
    for (const auto& p : scene) {
      const Vector3d q = T_gripper_camera * p;
      for (const auto& b : boxes)
        if (((q - b.centre).cwiseAbs().array() <= b.half.array()).all())
          return void(v = kCollision);
      // Points between the pads set the closing width.
      if (std::abs(q.y()) <= gripper.finger_width / 2 && q.z() <= gripper.pad_depth / 2 &&
          q.z() >= -gripper.pad_depth / 2 && std::abs(q.x()) < gripper.max_opening / 2)
        reach = std::max(reach, std::abs(q.x()));
    }
    g.opening = std::min(gripper.max_opening, 2 * reach + 0.01);
    g.T_base_gripper = robot.T_base_camera * g.T_camera_gripper;
    if (g.T_base_gripper.linear().col(2).dot(robot.approach_axis) < cos_cone)
      return void(v = kCone);
    if (!robot.workspace.contains(g.T_base_gripper.translation())) return void(v = kWorkspace);
    g.task = s.task[i], g.stability = s.stability[i];
    g.score =
        opt.gate ? g.stability : g.task * nets::prior_corrected(g.stability, stability_weight);
    v = kValid;
  };
  const auto valid_ones = [&] {
    std::vector<std::size_t> valid;
    for (std::size_t i = 0; i < verdict.size(); ++i)
      if (verdict[i] == kValid) valid.push_back(i);
    return valid;
  };
  core::parallel_for(s.candidates.size(), [&](std::size_t i) { judge(i, opt.min_stability); });
  for (const int v : verdict) {
    int* counts[] = {&s.counts.unstable, &s.counts.unsuitable, &s.counts.collision,
                     &s.counts.outside_cone, &s.counts.outside_workspace};
    if (v < kIk) ++*counts[v];
  }
  auto valid = valid_ones();
  if (valid.empty() && opt.fallback) {
    // The fallback: TOG-S's threshold dropped, so that the task-suitable grasp TOG-S doubts
    // least still beats none. The counts stay those of the paper's rule.
    core::parallel_for(s.candidates.size(), [&](std::size_t i) {
      if (verdict[i] == kUnstable) judge(i, 0);
    });
    valid = valid_ones();
    s.fallback = !valid.empty();
  }
  timer.lap("collision+reach");

  std::sort(valid.begin(), valid.end(), [&](std::size_t a, std::size_t b) {
    return ranked[a].score != ranked[b].score ? ranked[a].score > ranked[b].score : a < b;
  });
  // Inverse kinematics last, in rank order until top_k pass: it is the slowest test.
  for (const std::size_t i : valid) {
    if (static_cast<int>(s.top.size()) == opt.top_k) break;
    auto& g = ranked[i];
    if (ik && !ik->solve(g.T_base_gripper * robot.T_tip_tcp.inverse(), &g.joints)) {
      s.counts.no_ik += !s.fallback;
      continue;
    }
    s.top.push_back(g);
  }
  s.counts.valid = s.fallback ? 0 : static_cast<int>(valid.size()) - s.counts.no_ik;
  timer.lap("ranking+ik");
  return s;
}

}  // namespace tograsp::robot
