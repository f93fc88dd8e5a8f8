#include <gtest/gtest.h>
#include <set>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/graspit.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/hand/ik.hpp"

namespace tograsp::hand {
namespace {

using Eigen::Vector3d;

Beta random_beta(core::Rng& rng) {
  Beta b;
  for (int i = 0; i < kJoints; ++i) b[i] = rng.uniform(joints()[i].lower, joints()[i].upper);
  return b;
}

geometry::Pose random_pose(core::Rng& rng) {
  return geometry::make_pose(
      geometry::rotation_from_euler(
          Vector3d(rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3))),
      Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(0.3, 0.7)));
}

TEST(HandModel, RestPoseMatchesTheFrameConvention) {
  const HandModel model;
  const Keypoints kp = model.keypoints(Beta::Zero());
  EXPECT_EQ(kp[0], Vector3d::Zero());
  // x: wrist to middle MCP; the straight middle finger ends at the hand length.
  EXPECT_NEAR(kp[3].y(), 0.0, 1e-12);
  EXPECT_NEAR(kp[3].z(), 0.0, 1e-12);
  EXPECT_NEAR(kp[14].x(), 0.19, 1e-9);
  // The thumb is on the -y side, the pinky on +y.
  EXPECT_LT(kp[8].y(), kp[11].y());
  EXPECT_GT(kp[20].y(), kp[14].y());
  // Flexing a finger moves its tip towards the palm side (+z).
  Beta b = Beta::Zero();
  b[9] = 0.8;  // middle MCP flexion
  EXPECT_GT(model.keypoints(b)[14].z(), 0.05);
  // Everything scales with the hand length.
  const HandModel small(0.17);
  EXPECT_NEAR(small.keypoints(Beta::Zero())[14].x(), 0.17, 1e-9);
  EXPECT_THROW(HandModel(0.5), core::InputError);
}

TEST(HandModel, LimitsAndChecks) {
  Beta b = Beta::Constant(10.0);
  const Beta c = HandModel::clamp(b);
  for (int i = 0; i < kJoints; ++i) EXPECT_DOUBLE_EQ(c[i], joints()[i].upper);
  EXPECT_NO_THROW(HandModel::check(c, "t"));
  EXPECT_THROW(HandModel::check(b, "t"), core::InputError);
  b = Beta::Zero();
  b[4] = std::nan("");
  EXPECT_THROW(HandModel::check(b, "t"), core::InputError);
  EXPECT_EQ(joints().size(), 21u);
  EXPECT_EQ(keypoint_names()[1], "thumb_mcp");
  EXPECT_EQ(keypoint_names()[6], "thumb_pip");
}

TEST(HandModel, CapsulesAndSkinFollowTheKeypoints) {
  const HandModel model;
  core::Rng rng(4);
  const Beta b = random_beta(rng);
  const auto posed = model.pose(b);
  const auto& caps = posed.capsules;
  const Keypoints kp = model.keypoints(b);
  // The last capsule of each finger ends at its tip keypoint.
  for (int f = 0; f < 5; ++f) {
    const auto& c = caps[caps.size() - 15 + 3 * f + 2];
    EXPECT_EQ(c.link, 1 + 3 * f + 2);
    EXPECT_LT((c.b - kp[6 + 3 * f + 2]).norm(), 1e-12);
  }
  // Every pad lies on its capsule's surface, its normal pointing away from the axis.
  ASSERT_EQ(posed.pads.size(), 18u);
  for (std::size_t p = 3; p < posed.pads.size(); ++p) {
    const auto& pad = posed.pads[p];
    const auto& c = caps[caps.size() - 15 + (p - 3)];
    EXPECT_EQ(pad.link, c.link);
    const Vector3d axis = (c.b - c.a).normalized();
    const Vector3d off = pad.point - c.a;
    EXPECT_NEAR((off - off.dot(axis) * axis).norm(), c.radius, 1e-9);
    EXPECT_NEAR(pad.normal.dot(c.b - c.a), 0.0, 1e-9);
  }
  std::vector<int> links;
  const geometry::Mesh skin = model.skin(b, &links);
  EXPECT_TRUE(geometry::is_watertight(skin));
  EXPECT_EQ(links.size(), skin.vertices.size());
  EXPECT_EQ(*std::max_element(links.begin(), links.end()), kLinks - 1);
  EXPECT_GT(geometry::volume(skin), 1e-4);  // a hand is a few hundred cm^3 (capsules overlap)
}

TEST(HandIk, RoundTripOnNoiseFreeKeypoints) {
  const HandModel model;
  core::Rng rng(12);
  double mean = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Beta b = random_beta(rng);
    const geometry::Pose pose = random_pose(rng);
    const IkResult fit = fit_keypoints(model, posed_keypoints(model, pose, b));
    EXPECT_LT(fit.mean_error, 1e-3) << trial;
    EXPECT_NO_THROW(HandModel::check(fit.beta, "fit"));
    EXPECT_LT(geometry::rotation_angle_between(fit.T_frame_hand.linear(), pose.linear()), 0.02);
    mean += fit.mean_error / 20;
  }
  EXPECT_LT(mean, 2e-4);
}

TEST(HandIk, FitsScaleAndToleratesNoise) {
  const HandModel model;
  core::Rng rng(3);
  const Beta b = random_beta(rng);
  const geometry::Pose pose = random_pose(rng);
  Keypoints target = posed_keypoints(model, pose, b, 1.1);
  IkOptions opt;
  opt.fit_scale = true;
  const IkResult fit = fit_keypoints(model, target, opt);
  EXPECT_NEAR(fit.scale, 1.1, 0.01);
  EXPECT_LT(fit.mean_error, 1e-3);
  for (auto& p : target)
    p += Vector3d(rng.normal(0, 0.005), rng.normal(0, 0.005), rng.normal(0, 0.005));
  const IkResult noisy = fit_keypoints(model, target, opt);
  EXPECT_LT(noisy.mean_error, 0.008);  // the fit cannot explain the noise, but stays near it
  Keypoints bad = target;
  bad[5].x() = std::nan("");
  EXPECT_THROW(fit_keypoints(model, bad), core::InputError);
}

TEST(GraspIt, CrossCheckWithTheHumanHandModel) {
  TOGRASP_REQUIRE_DATA(file, "graspit/HumanHand/HumanHand20DOF.xml");
  const GraspItHand gh = load_graspit_hand(file);
  EXPECT_EQ(gh.dofs, 20);
  ASSERT_EQ(gh.chains.size(), 5u);
  // Every GraspIt DOF maps to a distinct one of ours; ours has one more (thumb_cmc_rot).
  std::set<int> targets(graspit_dof_to_beta().begin(), graspit_dof_to_beta().end());
  EXPECT_EQ(targets.size(), 20u);
  EXPECT_EQ(targets.count(2), 0u);
  // Phalanx lengths relative to the middle finger agree within 30 %.
  const HandModel model;
  const auto lengths = graspit_segment_lengths(gh);
  const double gm = lengths[1][0] + lengths[1][1] + lengths[1][2];
  const auto& ours = model.segment_lengths();
  const double om = ours[kMiddle][0] + ours[kMiddle][1] + ours[kMiddle][2];
  for (std::size_t c = 0; c < 5; ++c) {
    const Finger f = graspit_chain_fingers()[c];
    for (std::size_t k = 0; k < lengths[c].size(); ++k) {
      EXPECT_NEAR(ours[f][k] / om, lengths[c][k] / gm, 0.3 * lengths[c][k] / gm) << c << " " << k;
    }
  }
  // Joint ranges overlap over at least half of the narrower one.
  for (const auto& chain : gh.chains) {
    for (const auto& j : chain) {
      const auto& o = joints()[graspit_dof_to_beta()[j.dof]];
      const double lo = std::max(o.lower * 180 / M_PI, j.min_deg),
                   hi = std::min(o.upper * 180 / M_PI, j.max_deg);
      const double narrower = std::min((o.upper - o.lower) * 180 / M_PI, j.max_deg - j.min_deg);
      EXPECT_GT(hi - lo, 0.5 * narrower) << o.name << " vs d" << j.dof;
    }
  }
}

}  // namespace
}  // namespace tograsp::hand
