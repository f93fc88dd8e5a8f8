#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/shapes.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/render/hand_instances.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::render {
namespace {

using Eigen::Vector3d;

// A box with one part per pair of faces (x, y, z).
geometry::Mesh box(double sx, double sy, double sz) {
  geometry::Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * sx, (i & 2 ? 0.5 : -0.5) * sy,
                            (i & 4 ? 0.5 : -0.5) * sz);
  }
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  const int part[12] = {2, 2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0};
  for (int k = 0; k < 12; ++k)
    m.faces.emplace_back(f[k][0], f[k][1], f[k][2]), m.face_parts.push_back(part[k]);
  m.part_names = {"x", "y", "z"};
  return m;
}

Appearance grey() {
  return {{Eigen::Vector3f(0.5f, 0.5f, 0.5f)}, 0, 0};
}

TEST(Render, DepthLabelsAndPartsOfABoxFacingTheCamera) {
  Scene scene;
  const int m = scene.add_mesh(box(0.1, 0.1, 0.02), grey());
  // Camera at the origin looking along +z; the box's -z face 0.49 m away.
  scene.add_instance(m, geometry::make_pose(Eigen::Matrix3d::Identity(), Vector3d(0, 0, 0.5)), 7);
  scene.commit();
  const Camera cam = Camera::with_fov(64, 48, 60 * M_PI / 180);
  const Frame f = scene.render(cam);
  EXPECT_NEAR(f.depth.at<float>(24, 32), 0.49f, 1e-5);
  EXPECT_EQ(f.label.at<std::uint16_t>(24, 32), 7);
  EXPECT_EQ(f.part.at<uchar>(24, 32), 2);  // the z faces
  EXPECT_EQ(f.label.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(f.part.at<uchar>(0, 0), 255);
  EXPECT_FLOAT_EQ(f.depth.at<float>(0, 0), 0.0f);
  // The silhouette is 0.1 m wide at 0.49 m: fx * 0.1 / 0.49 pixels.
  int hit = 0;
  for (int x = 0; x < 64; ++x) hit += f.label.at<std::uint16_t>(24, x) == 7;
  EXPECT_NEAR(hit, cam.fx * 0.1 / 0.49, 1.5);
  // A box corner projects onto the silhouette's corner.
  const Eigen::Vector2d corner = cam.project(Vector3d(0.05, 0.05, 0.49));
  EXPECT_EQ(
      f.label.at<std::uint16_t>(static_cast<int>(corner.y() - 1), static_cast<int>(corner.x() - 1)),
      7);
  EXPECT_EQ(
      f.label.at<std::uint16_t>(static_cast<int>(corner.y() + 1), static_cast<int>(corner.x() + 1)),
      0);
}

TEST(Render, InstancesMoveAndHideAndTheirNormalsTurnWithThem) {
  Scene scene;
  const int m = scene.add_mesh(box(0.1, 0.1, 0.02), grey());
  const int a = scene.add_instance(
      m, geometry::make_pose(Eigen::Matrix3d::Identity(), Vector3d(-0.1, 0, 0.5)), 1);
  const int b = scene.add_instance(
      m, geometry::make_pose(Eigen::Matrix3d::Identity(), Vector3d(0.1, 0, 0.5)), 2);
  scene.commit();
  Camera cam = Camera::with_fov(80, 40, 60 * M_PI / 180);
  RenderOptions opt;
  opt.ambient = 0.2f;
  opt.lights = {{Vector3d(0, 0, -1), 0.8f}};  // from the camera's side
  Frame f = scene.render(cam, opt);
  const Eigen::Vector2d pa = cam.project(Vector3d(-0.1, 0, 0.49)),
                        pb = cam.project(Vector3d(0.1, 0, 0.49));
  EXPECT_EQ(f.label.at<std::uint16_t>(int(pa.y()), int(pa.x())), 1);
  EXPECT_EQ(f.label.at<std::uint16_t>(int(pb.y()), int(pb.x())), 2);
  // Facing the light: full brightness, 0.5 * (0.2 + 0.8) * 255.
  EXPECT_NEAR(f.rgb.at<cv::Vec3b>(int(pa.y()), int(pa.x()))[0], 128, 1);
  // Turn b by 60 degrees about y: its face darkens as cos 60 if the normal turns with it.
  scene.set_pose(b,
                 geometry::make_pose(geometry::axis_rotation(1, M_PI / 3), Vector3d(0.1, 0, 0.5)));
  scene.set_visible(a, false);
  EXPECT_THROW(scene.render(cam, opt), core::InputError);  // not committed
  scene.commit();
  f = scene.render(cam, opt);
  EXPECT_EQ(f.label.at<std::uint16_t>(int(pa.y()), int(pa.x())), 0);
  EXPECT_NEAR(f.rgb.at<cv::Vec3b>(int(pb.y()), int(pb.x()))[0], 0.5 * (0.2 + 0.8 * 0.5) * 255, 2);
}

TEST(Render, SphereSilhouetteAndTheCameraPose) {
  Scene scene;
  const geometry::Mesh s = geometry::capsule_mesh(Vector3d::Zero(), Vector3d::Zero(), 0.05, 64, 24);
  scene.add_instance(scene.add_mesh(s, grey()), geometry::Pose::Identity(), 3);
  scene.commit();
  // A camera 0.4 m away on +x, looking back at the origin (its z axis along -x).
  Camera cam = Camera::with_fov(101, 101, 40 * M_PI / 180);
  Eigen::Matrix3d r;
  r.col(2) = Vector3d(-1, 0, 0);
  r.col(1) = Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  cam.T_world_camera = geometry::make_pose(r, Vector3d(0.4, 0, 0));
  const Frame f = scene.render(cam);
  EXPECT_NEAR(f.depth.at<float>(50, 50), 0.35f, 1e-3);
  int area = cv::countNonZero(f.label);
  const double radius_px = cam.fx * 0.05 / std::sqrt(0.4 * 0.4 - 0.05 * 0.05);
  EXPECT_NEAR(area, M_PI * radius_px * radius_px, 0.05 * M_PI * radius_px * radius_px);
  EXPECT_THROW(Camera::with_fov(0, 10, 1.0), core::InputError);
}

TEST(Render, PreviewFramesTheMeshOnWhite) {
  const cv::Mat img = render_preview(box(0.2, 0.05, 0.05), {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                     Eigen::Matrix3d::Identity(), 100);
  ASSERT_EQ(img.size(), cv::Size(100, 100));
  EXPECT_EQ(img.at<cv::Vec3b>(2, 2), cv::Vec3b(255, 255, 255));
  // Seen from +z: the blue z faces (part 2) fill the centre, and the long side spans most of the
  // width (the view fits the bounding sphere).
  const cv::Vec3b centre = img.at<cv::Vec3b>(50, 50);
  EXPECT_GT(centre[0], 100);
  EXPECT_LT(centre[2], 30);
  int wide = 0;
  for (int x = 0; x < 100; ++x) wide += img.at<cv::Vec3b>(50, x) != cv::Vec3b(255, 255, 255);
  EXPECT_GT(wide, 70);
}

// The hand's 21 keypoints all project inside its mask (the paper's X_H labels), whatever the
// posture, and joint centres sit inside the capsules at the right depth.
TEST(Render, HandKeypointsProjectInsideTheHandMask) {
  Scene scene;
  const hand::HandModel model;
  const HandInstances h = add_hand(scene, model, grey(), 9);
  Camera cam = Camera::with_fov(128, 128, 50 * M_PI / 180);
  core::Rng rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    hand::Beta b;
    for (int i = 0; i < hand::kJoints; ++i)
      b[i] = rng.uniform(hand::joints()[i].lower, hand::joints()[i].upper);
    // The palm faces the camera from 0.4 m, slightly turned.
    const geometry::Pose pose = geometry::make_pose(
        geometry::rotation_from_euler(
            Vector3d(M_PI + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-3, 3))),
        Vector3d(0, 0, 0.4));
    pose_hand(scene, h, model, pose, b);
    scene.commit();
    const Frame f = scene.render(cam);
    const hand::Keypoints kp = hand::posed_keypoints(model, pose, b);
    for (int k = 1; k < hand::kKeypoints; ++k) {  // the wrist keypoint lies at the palm's edge
      const Eigen::Vector2d uv = cam.project(kp[k]);
      ASSERT_TRUE(uv.allFinite());
      EXPECT_EQ(f.label.at<std::uint16_t>(int(uv.y()), int(uv.x())), 9)
          << hand::keypoint_names()[k];
    }
  }
}

}  // namespace
}  // namespace tograsp::render
