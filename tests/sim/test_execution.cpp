#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/sim/execution.hpp"

namespace tograsp::sim {
namespace {

using Eigen::Vector3d;

core::Config yaml(const std::string& text) {
  return core::Config::parse(text, "err.yaml");
}

TEST(ErrorModel, TheBuiltinIsTheConfigsAndRefusesBadSpreads) {
  const auto m = ErrorModel::builtin();
  EXPECT_DOUBLE_EQ(m.translation_sd, 0.002);
  EXPECT_DOUBLE_EQ(m.rotation_sd_deg, 2.0);
  EXPECT_DOUBLE_EQ(m.friction_min, 0.6);
  EXPECT_DOUBLE_EQ(m.friction_max, 1.0);
  TOGRASP_EXPECT_THROW_MSG(
      ErrorModel::from_config(
          yaml("translation_sd: -0.001\nrotation_sd_deg: 2\nfriction: [0.6, 1.0]\n")),
      core::InputError, "translation_sd");
  TOGRASP_EXPECT_THROW_MSG(
      ErrorModel::from_config(
          yaml("translation_sd: 0.001\nrotation_sd_deg: -1\nfriction: [0.6, 1.0]\n")),
      core::InputError, "rotation_sd_deg");
  TOGRASP_EXPECT_THROW_MSG(
      ErrorModel::from_config(
          yaml("translation_sd: 0.001\nrotation_sd_deg: 1\nfriction: [1.0, 0.6]\n")),
      core::InputError, "friction");
  TOGRASP_EXPECT_THROW_MSG(ErrorModel::load("/nonexistent/err.yaml"), core::InputError,
                           "/nonexistent/err.yaml");
}

// The draws repeat for a seed, differ for another, and have the model's spreads: 4000 draws
// give the per-axis sd within 5 % and the friction's range and mean.
TEST(ErrorModel, DrawsAreReproducibleAndHaveTheModelsSpreads) {
  const auto m = ErrorModel::builtin();
  core::Rng a(7), b(7), c(8);
  const auto pa = draw_perturbations(m, 4000, a), pb = draw_perturbations(m, 4000, b),
             pc = draw_perturbations(m, 10, c);
  ASSERT_EQ(pa.size(), 4000u);
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].delta.matrix(), pb[i].delta.matrix());
    ASSERT_EQ(pa[i].friction, pb[i].friction);
  }
  EXPECT_NE(pa[0].delta.matrix(), pc[0].delta.matrix());
  Vector3d sq = Vector3d::Zero();
  double angle_sq = 0, friction = 0;
  for (const auto& p : pa) {
    sq += p.delta.translation().cwiseAbs2();
    angle_sq += std::pow(Eigen::AngleAxisd(p.delta.linear()).angle(), 2);
    EXPECT_GE(p.friction, 0.6);
    EXPECT_LT(p.friction, 1.0);
    friction += p.friction;
  }
  const Vector3d sd = (sq / 4000).cwiseSqrt();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sd[k], 0.002, 0.0001) << k;
  // The angle of a rotation vector with 2 deg per axis: sqrt(3) * 2 deg in RMS.
  EXPECT_NEAR(std::sqrt(angle_sq / 4000) * 180 / M_PI, std::sqrt(3.0) * 2, 0.15);
  EXPECT_NEAR(friction / 4000, 0.8, 0.01);
  // No spread: the chosen pose itself.
  ErrorModel none = m;
  none.translation_sd = none.rotation_sd_deg = 0;
  core::Rng d(7);
  for (const auto& p : draw_perturbations(none, 5, d))
    EXPECT_TRUE(testing::near_matrix(p.delta.matrix(), Eigen::Matrix4d::Identity(), 0));
}

TEST(ErrorModel, PerturbedMovesInTheGrippersFrame) {
  geometry::Pose chosen = geometry::Pose::Identity();
  chosen.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).matrix();
  chosen.translation() = Vector3d(0.1, 0, 0);
  Perturbation p;
  p.delta.translation() = Vector3d(0.001, 0, 0);  // along the gripper's x: the object's y
  const auto T = perturbed(chosen, p);
  EXPECT_TRUE(testing::near_matrix(T.translation(), Vector3d(0.1, 0.001, 0), 1e-12));
}

// A 5 cm cube across its faces holds under every draw of the builtin model; turned 45 degrees
// about the approach, the fingers meet its edges and the analytic test fails in every draw.
TEST(RobustLift, TheCubeHoldsUnderEveryDrawAndItsEdgesFailAnalytically) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  const auto gripper = grasp::Gripper::builtin();
  const LiftTrial trial(cube, gripper);
  grasp::SurfaceGrasp g;  // from above, the TCP at the cube's centre
  g.point = Vector3d(0, 0, 0.025);
  g.normal = Vector3d::UnitZ();
  g.offset = -0.025;
  const geometry::Pose across = grasp::gripper_pose(g);
  core::Rng rng(3);
  const auto draws = draw_perturbations(ErrorModel::builtin(), 8, rng);
  const auto held = robust_lift(trial, across, draws);
  ASSERT_EQ(held.size(), 8u);
  for (std::size_t k = 0; k < held.size(); ++k) EXPECT_TRUE(held[k]) << k;
  EXPECT_DOUBLE_EQ(robust_antipodal(cube, across, gripper, draws), 1.0);
  geometry::Pose edges = across;
  edges.linear() = across.linear() * Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()).matrix();
  EXPECT_DOUBLE_EQ(robust_antipodal(cube, edges, gripper, draws), 0.0);
}

}  // namespace
}  // namespace tograsp::sim
