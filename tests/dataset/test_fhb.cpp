#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/dataset/fhb.hpp"
#include "tograsp/dataset/reader.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/render/hand_instances.hpp"

namespace tograsp::dataset {
namespace {

namespace fs = std::filesystem;
using tograsp::testing::TempDir;

struct Truth {
  geometry::Pose T_camera_hand;
  hand::Beta beta;
};

// An FHB-layout folder written from our hand model: two frames with rendered colour images
// and one whose image is missing; skeletons in millimetres in the world frame.
std::vector<Truth> write_fixture(const fs::path& root, const hand::HandModel& model) {
  const FhbCamera camera;
  const fs::path seq = "Subject_1/pour_juice_bottle/1";
  fs::create_directories(root / "Hand_pose_annotation_v1" / seq);
  fs::create_directories(root / "Video_files" / seq / "color");
  std::ofstream skeleton(root / "Hand_pose_annotation_v1" / seq / "skeleton.txt");
  render::Scene scene;
  const auto hand = render::add_hand(scene, model, {{Eigen::Vector3f(0.85f, 0.6f, 0.5f)}}, 1);
  render::Camera cam;
  cam.fx = camera.fx, cam.fy = camera.fy, cam.cx = camera.cx, cam.cy = camera.cy;
  cam.width = 1920, cam.height = 1080;
  std::vector<Truth> truth;
  for (int t = 0; t < 3; ++t) {
    Truth tr;
    tr.beta = hand::HandModel::clamp(hand::Beta::Constant(0.15 + 0.1 * t));
    tr.T_camera_hand = geometry::make_pose(
        geometry::rotation_from_euler(Eigen::Vector3d(1.2 + 0.2 * t, -0.3, 0.4 * t)),
        Eigen::Vector3d(0.02 * t - 0.03, 0.05, 0.45));
    truth.push_back(tr);
    const hand::Keypoints kp = hand::posed_keypoints(model, tr.T_camera_hand, tr.beta);
    skeleton << t;
    for (const auto& k : kp) {
      const Eigen::Vector4d world = camera.T_camera_world.inverse() * (1000 * k).homogeneous();
      skeleton << ' ' << std::setprecision(10) << world.x() << ' ' << world.y() << ' ' << world.z();
    }
    skeleton << '\n';
    if (t == 2) continue;  // the last frame has no colour image
    render::pose_hand(scene, hand, model, tr.T_camera_hand, tr.beta);
    scene.commit();
    render::RenderOptions opt;
    opt.background = Eigen::Vector3f(0.2f, 0.3f, 0.35f);
    cv::imwrite(
        (root / "Video_files" / seq / "color" / fmt::format("color_{:04d}.jpeg", t)).string(),
        scene.render(cam, opt).rgb);
  }
  return truth;
}

TEST(Fhb, ReadsTheLayoutIntoCameraKeypoints) {
  TempDir tmp;
  const hand::HandModel model;
  const auto truth = write_fixture(tmp / "fhb", model);
  const auto frames = read_fhb(tmp / "fhb");
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].subject, "Subject_1");
  EXPECT_EQ(frames[1].action, "pour_juice_bottle");
  EXPECT_EQ(frames[1].frame, 1);
  EXPECT_TRUE(fs::exists(frames[1].color));
  const auto kp = hand::posed_keypoints(model, truth[1].T_camera_hand, truth[1].beta);
  for (int k = 0; k < hand::kKeypoints; ++k)
    EXPECT_NEAR((frames[1].keypoints[k] - kp[k]).norm(), 0, 1e-6);

  std::ofstream(tmp / "fhb/Hand_pose_annotation_v1/Subject_1/pour_juice_bottle/1/skeleton.txt",
                std::ios::app)
      << "3 1 2 3\n";
  try {
    read_fhb(tmp / "fhb");
    FAIL() << "a short line was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("skeleton.txt:4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_fhb(tmp / "nowhere"), core::InputError);
}

TEST(Fhb, ConvertsToAHandOnlyDatasetWithIkLabels) {
  TempDir tmp;
  const hand::HandModel model;
  const auto truth = write_fixture(tmp / "fhb", model);
  const FhbConvertStats s = convert_fhb(tmp / "fhb", tmp / "data", model);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.written, 2);
  EXPECT_EQ(s.missing_images, 1);
  EXPECT_LT(s.mean_ik_error_mm, 1.0);  // noise-free keypoints of our own model
  EXPECT_THROW(convert_fhb(tmp / "fhb", tmp / "data", model), core::InputError);

  ReaderOptions ro;
  ro.split = "";
  ro.shuffle = false;
  Reader reader(tmp / "data", ro);
  reader.start_epoch(0);
  Batch b;
  ASSERT_TRUE(reader.next(b));
  ASSERT_EQ(b.size, 2);
  EXPECT_EQ(b.image_size, 128);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(b.category[i], "");
    const Eigen::Vector3d p(b.p_hand[3 * i], b.p_hand[3 * i + 1], b.p_hand[3 * i + 2]);
    EXPECT_NEAR((p - truth[i].T_camera_hand.translation()).norm(), 0, 2e-3);
    for (int j = 0; j < hand::kJoints; ++j)
      EXPECT_NEAR(b.beta[hand::kJoints * i + j], truth[i].beta[j], 0.1) << "joint " << j;
  }
  // The hand crop is centred on the hand: its pixels (unlike the background) gather there.
  const auto record = read_samples(tmp / "data")[0];
  const cv::Mat crop = cv::imread((fs::path(record["shard_dir"].get<std::string>()) /
                                   record["files"]["hand_crop"].get<std::string>())
                                      .string());
  ASSERT_FALSE(crop.empty());
  int hand_pixels = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int y = 0; y < crop.rows; ++y)
    for (int x = 0; x < crop.cols; ++x)
      if (cv::norm(crop.at<cv::Vec3b>(y, x), cv::Vec3b(89, 77, 51)) > 40)
        ++hand_pixels, centre += Eigen::Vector2d(x, y);
  EXPECT_GT(hand_pixels, static_cast<int>(crop.total() / 10));
  centre /= std::max(1, hand_pixels);
  EXPECT_LT((centre - Eigen::Vector2d(crop.cols / 2.0, crop.rows / 2.0)).norm(), crop.cols / 4.0);
}

}  // namespace
}  // namespace tograsp::dataset
