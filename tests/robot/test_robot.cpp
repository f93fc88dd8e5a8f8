#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <map>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/shapes.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/render/renderer.hpp"
#include "tograsp/robot/pipeline.hpp"
#include "tograsp/robot/segment.hpp"
#include "tograsp/robot/select.hpp"
#include "tograsp/robot/simulate.hpp"
#include "tograsp/robot/tag.hpp"

namespace {

using namespace tograsp;
using Eigen::Vector3d;

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

geometry::Mesh make(const std::string& category, std::uint64_t seed = 3) {
  const auto reg = objects::CategoryRegistry::builtin();
  core::Rng rng(seed);
  return objects::generate_object(reg.get(category), rng).mesh;
}

TEST(Tag, PoseOnARenderedViewWithin5mmAnd2deg) {
  for (const double elevation : {40.0, 60.0, 80.0}) {
    robot::SceneOptions o;
    o.elevation_deg = elevation, o.azimuth_deg = -70, o.depth_noise = 0.001;
    const auto sim = robot::simulate_view(make("knife"), o, 1);
    auto tags = robot::detect_tags(sim.view.rgb, sim.view.camera, o.family, o.tag_size);
    ASSERT_EQ(tags.size(), 1u) << "elevation " << elevation;
    ASSERT_TRUE(robot::refine_tag_pose(tags[0], sim.view));
    EXPECT_EQ(tags[0].id, o.tag_id);
    const auto& T = tags[0].T_camera_tag;
    EXPECT_LT((T.translation() - sim.T_camera_tag.translation()).norm(), 0.005) << elevation;
    EXPECT_LT(angle_deg(T.linear(), sim.T_camera_tag.linear()), 2.0) << elevation;
  }
}

TEST(Tag, NoTagInAnEmptyImageAndBadFamilyThrows) {
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  const auto cam = render::Camera::with_fov(640, 480, 1.0);
  EXPECT_TRUE(robot::detect_tags(grey, cam, "tag36h11", 0.05).empty());
  EXPECT_THROW(robot::detect_tags(grey, cam, "tag99h1", 0.05), core::InputError);
  EXPECT_THROW(robot::tag_mesh("tag36h11", 100000, 0.05), core::InputError);
}

// Of the object's pixels more than `height` above the true table, the share segmented.
double recall_above(const robot::SimulatedView& sim, const robot::Segmentation& seg,
                    double height) {
  cv::Mat mask(sim.frame.label.size(), CV_8U, cv::Scalar(0));
  for (const int p : seg.pixels) mask.at<std::uint8_t>(p / mask.cols, p % mask.cols) = 1;
  int all = 0, kept = 0;
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const auto& q = sim.view.points.at<cv::Vec3f>(r, c);
      if (sim.frame.label.at<std::uint16_t>(r, c) != robot::kObjectLabel || !std::isfinite(q[2]))
        continue;
      if (sim.table.head<3>().dot(Vector3d(q[0], q[1], q[2])) + sim.table[3] < height) continue;
      ++all, kept += mask.at<std::uint8_t>(r, c);
    }
  return static_cast<double>(kept) / std::max(1, all);
}

TEST(Segment, KeepsTheObjectAndDropsTableAndTag) {
  for (const std::string category : {"knife", "bottle", "spoon"}) {
    robot::SceneOptions o;
    o.depth_noise = 0.001;
    const auto sim = robot::simulate_view(make(category), o, 2);
    const auto seg = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, {}, "sim");
    int object = 0, other = 0;
    for (const int p : seg.pixels) {
      const int label = sim.frame.label.at<std::uint16_t>(p / o.width, p % o.width);
      (label == robot::kObjectLabel ? object : other) += 1;
    }
    EXPECT_GT(object, 0.97 * seg.pixels.size()) << category;  // precision
    EXPECT_GT(recall_above(sim, seg, 0.008), 0.93) << category;
    if (category == "bottle") {
      EXPECT_GT(recall_above(sim, seg, 0), 0.93);
    }
    ASSERT_TRUE(seg.has_table);
    EXPECT_GT(seg.table.head<3>().dot(sim.table.head<3>()), std::cos(2 * M_PI / 180)) << category;
    EXPECT_NEAR(seg.table[3], sim.table[3], 0.005) << category;
    // Normals face the camera.
    for (std::size_t i = 0; i < seg.points.size(); i += 50)
      EXPECT_LT(seg.normals[i].dot(seg.points[i]), 0) << category;
  }
}

// Normals given with the view are the segmentation's, turned to face the camera; where the
// view has none (NaN) they are estimated.
TEST(Segment, NormalsGivenWithTheViewAreUsed) {
  const auto sim = robot::simulate_view(make("bottle"), {}, 2);
  robot::View view = sim.view;
  const cv::Vec3f given(0.6f, 0, 0.8f);  // pointing away from the camera: turned round
  view.normals = cv::Mat(view.points.size(), CV_32FC3, given);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int c = 0; c < view.normals.cols / 2; ++c)
    for (int r = 0; r < view.normals.rows; ++r) view.normals.at<cv::Vec3f>(r, c) = {nan, nan, nan};
  const auto estimated = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, {}, "sim");
  const auto seg = robot::segment_object(view, sim.T_camera_tag, std::nullopt, {}, "sim");
  ASSERT_EQ(seg.pixels, estimated.pixels);
  int taken = 0, kept = 0;
  for (std::size_t i = 0; i < seg.pixels.size(); ++i) {
    if (seg.pixels[i] % view.normals.cols < view.normals.cols / 2) {
      kept += seg.normals[i].isApprox(estimated.normals[i]);
    } else {
      taken += seg.normals[i].isApprox(Vector3d(-0.6, 0, -0.8), 1e-6);
    }
  }
  EXPECT_EQ(taken + kept, static_cast<int>(seg.pixels.size()));
  EXPECT_GT(taken, 0);
  EXPECT_GT(kept, 0);
}

TEST(Segment, TheYawOfAnElongatedObjectComesFromItsPoints) {
  for (const double yaw : {-30.0, 0.0, 25.0}) {
    robot::SceneOptions o;
    o.yaw_deg = yaw, o.depth_noise = 0.001;
    const auto sim = robot::simulate_view(make("knife"), o, 2);
    const auto seg = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, {}, "sim");
    // The object frame's x against the mesh's (handle to tip); z stays the tag's.
    EXPECT_LT(angle_deg(seg.T_camera_object.linear(), sim.T_camera_object.linear()), 5.0) << yaw;
  }
}

// A view ray-cast from boxes (centre, half extents; camera frame: at the origin, y down).
robot::View boxes_view(const std::vector<std::pair<Vector3d, Vector3d>>& boxes) {
  render::Scene scene;
  for (const auto& [centre, half] : boxes)
    scene.add_instance(scene.add_mesh(geometry::box_mesh(centre, half),
                                      {{Eigen::Vector3f(0.5f, 0.5f, 0.5f)}, 0, 0}),
                       geometry::Pose::Identity(), 1);
  scene.commit();
  robot::View v;
  v.camera = render::Camera::with_fov(160, 120, 60 * M_PI / 180);
  const auto frame = scene.render(v.camera);
  v.rgb = frame.rgb;
  v.points = cv::Mat(120, 160, CV_32FC3, cv::Scalar::all(std::nanf("")));
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const float z = frame.depth.at<float>(y, x);
      if (z <= 0) continue;
      v.points.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>((x + 0.5 - v.camera.cx) / v.camera.fx * z),
                    static_cast<float>((y + 0.5 - v.camera.cy) / v.camera.fy * z), z);
    }
  return v;
}

// A table 25 cm below a level camera, a wall behind it that fills more of the view, a box on
// the table near the camera and one near the wall: the support is the table, never the wall,
// and the object is the nearer box.
TEST(Segment, TheSupportIsTheTableNotTheWallBehindIt) {
  const auto view = boxes_view({{Vector3d(0, 0.26, 0.9), Vector3d(0.8, 0.01, 0.6)},    // table
                                {Vector3d(0, -0.2, 1.51), Vector3d(1.5, 0.46, 0.01)},  // wall
                                {Vector3d(0, 0.2, 0.7), Vector3d(0.03, 0.05, 0.03)},
                                {Vector3d(0.2, 0.2, 1.35), Vector3d(0.03, 0.05, 0.03)}});
  const auto seg = robot::segment_object(view, std::nullopt, std::nullopt, {}, "boxes");
  ASSERT_TRUE(seg.has_table);
  EXPECT_NEAR(seg.table[1], -1.0, 0.01);  // facing up (-y), 25 cm from the camera
  EXPECT_NEAR(seg.table[3], 0.25, 0.005);
  EXPECT_NEAR(seg.T_camera_object.translation().z(), 0.68, 0.03);
}

// An object seen alone: its faces are planes, but nothing stands on them, so there is no
// table, and the object is the whole view.
TEST(Segment, AnObjectAloneHasNoTable) {
  const auto view = boxes_view({{Vector3d(0.02, 0.01, 0.5), Vector3d(0.06, 0.04, 0.05)}});
  const auto seg = robot::segment_object(view, std::nullopt, std::nullopt, {}, "box");
  EXPECT_FALSE(seg.has_table);
  EXPECT_GT(seg.counts.object, 0.8 * seg.counts.valid);
}

// The object in the middle of the view is clear of the border; one cut by the image's edge is
// flagged.
TEST(Segment, AnObjectCutByTheImageEdgeIsFlagged) {
  const auto inside = boxes_view({{Vector3d(0.02, 0.01, 0.5), Vector3d(0.06, 0.04, 0.05)}});
  EXPECT_FALSE(robot::segment_object(inside, std::nullopt, std::nullopt, {}, "box").touches_border);
  const auto cut = boxes_view({{Vector3d(0.3, 0.01, 0.5), Vector3d(0.06, 0.04, 0.05)}});
  EXPECT_TRUE(robot::segment_object(cut, std::nullopt, std::nullopt, {}, "box").touches_border);
}

// A 45 cm bottle, taller than the default distance frames: the camera backs off until the
// whole object (and the tag) is inside the image with a 5 % border; a knife keeps the default.
// A knife on a rest: with the tag box's bottom above the rest, the points are the knife's,
// its thin blade included; with the default box the rest is taken for part of the object.
TEST(Segment, AKnifeOnARestIsSegmentedWithoutTheRest) {
  robot::SceneOptions o;
  o.depth_noise = 0.001, o.rest_height = 0.04;
  const auto mesh = make("knife", 5);
  const auto sim = robot::simulate_view(mesh, o, 2);
  const auto labels = [&](const robot::Segmentation& seg) {
    std::map<int, int> n;
    for (const int p : seg.pixels) ++n[sim.frame.label.at<std::uint16_t>(p / o.width, p % o.width)];
    return n;
  };
  const auto with_rest = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, {}, "sim");
  EXPECT_GT(labels(with_rest)[robot::kRestLabel], 50);  // the rest is taken for the object
  robot::SegmentOptions so;
  so.tag_box.min.z() = o.rest_height + 5e-4;
  const auto seg = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, so, "sim");
  EXPECT_DOUBLE_EQ(seg.rest_height, so.tag_box.min.z());
  auto n = labels(seg);
  EXPECT_LT(n[robot::kRestLabel], 0.02 * seg.pixels.size());
  EXPECT_GT(n[robot::kObjectLabel], 0.97 * seg.pixels.size());
  // The blade is seen: points nearest to blade faces.
  const geometry::DistanceField field(mesh);
  const geometry::Pose T_mesh_camera = sim.T_camera_object.inverse();
  int blade = 0;
  for (const auto& p : seg.points)
    blade += mesh.part_names[mesh.face_parts[field.nearest_face(T_mesh_camera * p)]] != "handle";
  EXPECT_GT(blade, 0.3 * seg.points.size());
}

TEST(Simulate, TheWholeObjectIsInTheImage) {
  for (const double height : {0.45, 0.02}) {
    SCOPED_TRACE(height);
    const auto mesh =
        geometry::box_mesh(Vector3d(0, 0, height / 2), Vector3d(0.03, 0.03, height / 2));
    const auto sim = robot::simulate_view(mesh, {}, 1);
    const cv::Mat& label = sim.frame.label;
    int object = 0, near_edge = 0;
    for (int r = 0; r < label.rows; ++r)
      for (int c = 0; c < label.cols; ++c) {
        if (label.at<std::uint16_t>(r, c) != robot::kObjectLabel) continue;
        ++object;
        near_edge += r < 0.04 * label.rows || r > 0.96 * label.rows || c < 0.04 * label.cols ||
                     c > 0.96 * label.cols;
      }
    EXPECT_GT(object, 100);
    EXPECT_EQ(near_edge, 0);
    const double distance =
        (sim.T_camera_tag.inverse().translation() - Vector3d(0, 0.075, 0.04)).norm();
    if (height < 0.1)
      EXPECT_NEAR(distance, 0.6, 1e-3);  // the tag lies 0.5 mm above the table
    else
      EXPECT_GT(distance, 0.65);
  }
}

TEST(Segment, NoPointsInTheBoxIsAnError) {
  robot::SceneOptions o;
  const auto sim = robot::simulate_view(make("knife"), o, 2);
  robot::SegmentOptions so;
  so.tag_box = {Vector3d(1, 1, 0), Vector3d(1.2, 1.2, 0.3)};  // far from the object
  EXPECT_THROW(robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, so, "sim"),
               core::InputError);
}

bool occupied_at(const geometry::VoxelGrid& g, const Vector3d& p) {
  const Eigen::Vector3d i = (p - g.frame.origin) / g.frame.voxel_size;
  if ((i.array() < 0).any() || (i.array() >= g.n()).any()) return false;
  return g.at(static_cast<int>(i.x()), static_cast<int>(i.y()), static_cast<int>(i.z()));
}

// Precision and recall of `a`'s occupied voxels against the solid `b` (frames may differ).
std::pair<double, double> overlap(const geometry::VoxelGrid& a, const geometry::VoxelGrid& b) {
  auto share = [](const geometry::VoxelGrid& x, const geometry::VoxelGrid& y) {
    int in = 0, all = 0;
    for (int i = 0; i < x.n(); ++i)
      for (int j = 0; j < x.n(); ++j)
        for (int k = 0; k < x.n(); ++k)
          if (x.at(i, j, k)) ++all, in += occupied_at(y, x.center(i, j, k));
    return static_cast<double>(in) / std::max(1, all);
  };
  return {share(a, b), share(b, a)};
}

TEST(ObjectGrid, CompletedViewOverlapsTheSolid) {
  for (const std::string category : {"bottle", "knife", "spoon"}) {
    robot::SceneOptions o;
    const auto mesh = make(category);
    const auto sim = robot::simulate_view(mesh, o, 4);
    const auto seg = robot::segment_object(sim.view, sim.T_camera_tag, std::nullopt, {}, "sim");
    const auto obj = robot::object_grid(seg);
    geometry::Mesh in_object = mesh;  // the truth in the segmentation's object frame
    geometry::transform(in_object, seg.T_camera_object.inverse() * sim.T_camera_object);
    const auto truth =
        geometry::voxelize_solid(in_object, geometry::fit_frame(geometry::bounds(in_object)));
    const auto [precision, recall] = overlap(obj.grid, truth);
    EXPECT_GT(precision, 0.7) << category;
    EXPECT_GT(recall, 0.6) << category;
  }
}

// TOG-T replaced by the truth (the handle is suitable), to test the frames from the view to
// the chosen gripper pose on the mesh.
TEST(Select, KnifeCutGraspsLieOnTheHandleAndClearTheTable) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto mesh = make("knife", 5);
  robot::SceneOptions o;
  o.yaw_deg = 30, o.depth_noise = 0.001;
  const auto sim = robot::simulate_view(mesh, o, 3);
  auto tags = robot::detect_tags(sim.view.rgb, sim.view.camera, o.family, o.tag_size);
  ASSERT_EQ(tags.size(), 1u);
  robot::refine_tag_pose(tags[0], sim.view);
  const auto seg = robot::segment_object(sim.view, tags[0].T_camera_tag, std::nullopt, {}, "sim");
  const geometry::Pose T_mesh_object = sim.T_camera_object.inverse() * tags[0].T_camera_tag;
  const geometry::DistanceField field(mesh);
  const int handle = 0;
  ASSERT_EQ(mesh.part_names[handle], "handle");
  const robot::Scorer oracle = [&](const geometry::VoxelGrid&,
                                   const std::vector<grasp::SurfaceGrasp>& g,
                                   std::vector<float>& task, std::vector<float>& stable) {
    task.clear(), stable.assign(g.size(), 0.8f);
    for (const auto& s : g)
      task.push_back(mesh.face_parts[field.nearest_face(T_mesh_object * s.point)] == handle ? 0.9f
                                                                                            : 0.1f);
  };
  const auto gripper = grasp::Gripper::builtin();
  robot::CandidateOptions co;
  co.top_k = 10;
  const auto sel = robot::select_grasps(sim.view, seg, oracle, gripper, {}, nullptr, co);
  ASSERT_EQ(sel.top.size(), 10u);
  EXPECT_GT(sel.counts.unsuitable, 0);
  EXPECT_GT(sel.counts.collision, 0);
  for (const auto& g : sel.top) {
    // Back on the mesh from the camera-frame gripper pose alone.
    const auto on_mesh =
        grasp::grasp_of_gripper(sim.T_camera_object.inverse() * g.T_camera_gripper, mesh);
    std::size_t face = 0;
    geometry::nearest_surface_point(mesh, on_mesh.point, &face);
    EXPECT_EQ(mesh.face_parts[face], handle);
    for (const auto& b : gripper.boxes(gripper.max_opening))
      for (int k = 0; k < 8; ++k) {
        const Vector3d c = g.T_camera_gripper * b.corner(k);
        EXPECT_GT(sim.table.head<3>().dot(c) + sim.table[3], 0.0);  // above the true table
      }
  }

  // TOG-S doubting every candidate: the paper's rule keeps none, the fallback the same handle
  // grasps (stability only scales their product), while the counts stay the paper's.
  const robot::Scorer doubtful = [&](const geometry::VoxelGrid& grid,
                                     const std::vector<grasp::SurfaceGrasp>& g,
                                     std::vector<float>& task, std::vector<float>& stable) {
    oracle(grid, g, task, stable);
    stable.assign(g.size(), 0.2f);
  };
  const auto none = robot::select_grasps(sim.view, seg, doubtful, gripper, {}, nullptr, co);
  EXPECT_TRUE(none.top.empty());
  EXPECT_FALSE(none.fallback);
  co.fallback = true;
  const auto fb = robot::select_grasps(sim.view, seg, doubtful, gripper, {}, nullptr, co);
  EXPECT_TRUE(fb.fallback);
  EXPECT_EQ(fb.counts.valid, 0);
  EXPECT_EQ(fb.counts.unstable, fb.counts.candidates);
  ASSERT_EQ(fb.top.size(), sel.top.size());
  for (std::size_t k = 0; k < fb.top.size(); ++k) {
    EXPECT_TRUE(fb.top[k].T_camera_gripper.isApprox(sel.top[k].T_camera_gripper)) << k;
    EXPECT_FLOAT_EQ(fb.top[k].stability, 0.2f);
  }
  // With a valid grasp the fallback changes nothing.
  const auto same = robot::select_grasps(sim.view, seg, oracle, gripper, {}, nullptr, co);
  EXPECT_FALSE(same.fallback);
  EXPECT_EQ(same.counts.valid, sel.counts.valid);

  // TOG-T prefers the handle, TOG-S the rest: the plain product ranks the handle first (0.9 x
  // 0.6 > 0.55 x 0.95); with TOG-S's odds divided by a training weight of 6, the handle's 0.6
  // is 0.2 and the rest's 0.95 is 0.76, and the rest comes first. The thresholds do not move.
  const robot::Scorer torn = [&](const geometry::VoxelGrid& grid,
                                 const std::vector<grasp::SurfaceGrasp>& g,
                                 std::vector<float>& task, std::vector<float>& stable) {
    oracle(grid, g, task, stable);
    for (std::size_t i = 0; i < g.size(); ++i) {
      const bool on_handle = task[i] > 0.5f;
      task[i] = on_handle ? 0.9f : 0.55f;
      stable[i] = on_handle ? 0.6f : 0.95f;
    }
  };
  co.fallback = false;
  const auto plain = robot::select_grasps(sim.view, seg, torn, gripper, {}, nullptr, co);
  ASSERT_FALSE(plain.top.empty());
  EXPECT_FLOAT_EQ(plain.top[0].task, 0.9f);
  EXPECT_NEAR(plain.top[0].score, 0.54, 1e-6);
  co.stability_weight = 6;
  const auto corrected = robot::select_grasps(sim.view, seg, torn, gripper, {}, nullptr, co);
  ASSERT_FALSE(corrected.top.empty());
  EXPECT_FLOAT_EQ(corrected.top[0].task, 0.55f);
  EXPECT_FLOAT_EQ(corrected.top[0].stability, 0.95f);
  EXPECT_NEAR(corrected.top[0].score, 0.55 * 0.95 / (0.95 + 6 * 0.05), 1e-6);
  EXPECT_EQ(corrected.counts.valid, plain.counts.valid);
  co.stability_weight = 0.5;
  EXPECT_THROW(robot::select_grasps(sim.view, seg, torn, gripper, {}, nullptr, co),
               core::InputError);
}

TEST(ArmIk, SolvesWhatForwardKinematicsReaches) {
  const robot::ArmIk arm(TOGRASP_TEST_DATA "/arm6.urdf", "base_link", "tool0");
  EXPECT_EQ(arm.joints(), 6);
  core::Rng rng(7);
  for (int t = 0; t < 5; ++t) {
    std::vector<double> q(6);
    for (double& a : q) a = rng.uniform(-1.5, 1.5);
    const auto T = arm.forward(q);
    std::vector<double> sol;
    ASSERT_TRUE(arm.solve(T, &sol));
    const auto F = arm.forward(sol);
    EXPECT_LT((F.translation() - T.translation()).norm(), 1e-3);
  }
  geometry::Pose far = geometry::Pose::Identity();
  far.translation() = Vector3d(3, 0, 0);  // beyond the arm's reach
  EXPECT_FALSE(arm.solve(far));
  EXPECT_THROW(robot::ArmIk(TOGRASP_TEST_DATA "/arm6.urdf", "base_link", "gripper"),
               core::InputError);
}

// A view without a tag is not the end of the request: the largest cluster is the object, and
// the outcome says so; with the tag in view the tag is used.
TEST(Pipeline, NoTagFallsBackToTheClusterAndSaysSo) {
  robot::SceneOptions o;
  auto sim = robot::simulate_view(make("bottle"), o, 2);
  const auto reg = objects::CategoryRegistry::builtin();
  robot::GraspRequest rq;
  rq.task = "pour";
  rq.candidates.points = 40;
  int called = 0;
  const robot::ScorerFor scorer_for = [&](const std::string& category) {
    EXPECT_EQ(category, "bottle");
    ++called;
    return robot::CategoryScorer(
        [](const geometry::VoxelGrid&, const std::vector<grasp::SurfaceGrasp>& g,
           std::vector<float>& t,
           std::vector<float>& s) { t.assign(g.size(), 1.f), s.assign(g.size(), 1.f); });
  };
  const auto gripper = grasp::Gripper::builtin();
  const auto tagged =
      robot::grasp_in_view(sim.view, rq, reg, gripper, {}, nullptr, scorer_for, "v");
  EXPECT_EQ(tagged.found_by, "tag");
  ASSERT_TRUE(tagged.tag.has_value());
  sim.view.rgb.setTo(cv::Scalar(255, 255, 255));  // no tag to see
  const auto cluster =
      robot::grasp_in_view(sim.view, rq, reg, gripper, {}, nullptr, scorer_for, "v");
  EXPECT_EQ(cluster.found_by, "cluster (no tag visible)");
  EXPECT_FALSE(cluster.tag.has_value());
  EXPECT_GT(cluster.segmentation.points.size(), 0.5 * tagged.segmentation.points.size());
  EXPECT_EQ(called, 2);
  rq.cluster = true;
  EXPECT_EQ(robot::grasp_in_view(sim.view, rq, reg, gripper, {}, nullptr, scorer_for, "v").found_by,
            "cluster");
}

}  // namespace
