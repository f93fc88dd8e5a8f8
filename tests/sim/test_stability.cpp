#include <gtest/gtest.h>

#include <set>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/sim/stability.hpp"

namespace tograsp::sim {
namespace {

using Eigen::Vector3d;

// A 5 cm cube gripped across its x faces from above, the TCP at its centre.
geometry::Pose across_the_cube(const Vector3d& shift = Vector3d::Zero(), double roll = 0) {
  grasp::SurfaceGrasp g;
  g.point = Vector3d(0, 0, 0.025) + shift;
  g.normal = Vector3d::UnitZ();
  g.roll = roll;
  g.offset = -0.025;
  return grasp::gripper_pose(g);
}

TEST(Stability, CubeBetweenTheFingersIsLifted) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  const LiftTrial trial(cube, grasp::Gripper::builtin());
  const auto held = trial.run(across_the_cube());
  EXPECT_TRUE(held.stable) << held.outcome << " shift " << held.shift << " turn " << held.turn_deg;
  EXPECT_EQ(held.outcome, "held");
  EXPECT_LT(held.shift, 0.005);
  // Deterministic.
  const auto again = trial.run(across_the_cube());
  EXPECT_EQ(again.shift, held.shift);
}

TEST(Stability, FingersBesideTheCubeFail) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  const LiftTrial trial(cube, grasp::Gripper::builtin());
  const auto beside = trial.run(across_the_cube(Vector3d(0, 0.07, 0)));
  EXPECT_FALSE(beside.stable);
  EXPECT_EQ(beside.outcome, "empty");
  const auto into = trial.run(across_the_cube(Vector3d(0.035, 0, 0)));
  EXPECT_FALSE(into.stable);
  EXPECT_EQ(into.outcome, "collision");
}

// The fingers close with the force limit whatever the width: a 2 mm plate gripped across its
// faces is reached and held, and so is a 3 kg bar 1 cm wide; 6 kg is beyond the limit's
// friction. A position servo's force fell with the travel left: it never reached the plate
// within the closing time and dropped the bar from 2 kg on.
TEST(Stability, ThinPartsAreSqueezedWithTheFullForce) {
  const auto gripper = grasp::Gripper::builtin();
  // Slabs standing on edge, thin along the closing axis x; gripped from above, the TCP 8 mm
  // below the top edge.
  grasp::SurfaceGrasp g;
  g.point = Vector3d(0, 0, 0.015);
  g.normal = Vector3d::UnitZ();
  g.offset = -0.008;
  const geometry::Pose T = grasp::gripper_pose(g);
  const auto lift = [&](double width, double kg) {
    LiftOptions o;
    o.density = kg / (width * 0.1 * 0.03);
    return LiftTrial(testing::box_mesh(width, 0.1, 0.03), gripper, o).run(T);
  };
  const auto plate = lift(0.002, 0.1);
  EXPECT_EQ(plate.outcome, "held") << plate.shift << " m, " << plate.turn_deg << " deg";
  const auto bar = lift(0.01, 3);
  EXPECT_EQ(bar.outcome, "held") << bar.shift << " m, " << bar.turn_deg << " deg";
  EXPECT_EQ(lift(0.01, 6).outcome, "dropped");
}

TEST(Stability, AntipodalLabel) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  const auto gripper = grasp::Gripper::builtin();
  const auto straight = antipodal(cube, across_the_cube(), gripper, 0.5);
  EXPECT_TRUE(straight.stable) << straight.outcome;
  EXPECT_NEAR(straight.width, 0.05, 1e-9);
  // Closing along the diagonal: the normals are 45 degrees off the line, beyond atan(0.5).
  const auto diagonal = antipodal(cube, across_the_cube(Vector3d::Zero(), M_PI / 4), gripper, 0.5);
  EXPECT_FALSE(diagonal.stable);
  EXPECT_EQ(diagonal.outcome, "outside cones");
  EXPECT_TRUE(antipodal(cube, across_the_cube(Vector3d::Zero(), M_PI / 4), gripper, 1.2).stable);
  EXPECT_EQ(antipodal(cube, across_the_cube(Vector3d(0, 0.07, 0)), gripper).outcome, "missed");
}

// The labelled candidates are the robot side's: its offsets, its rolls over half a turn and
// those turned by pi, every one of them drawn over enough candidates.
TEST(Stability, CandidatesAreTheRobotSidesGrid) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  core::Rng rng(4);
  const auto labels = label_candidates(cube, grasp::Gripper::builtin(), 96, rng);
  ASSERT_EQ(labels.size(), 96u);
  std::set<double> offsets;
  std::set<long> rolls;
  for (const auto& l : labels) {
    offsets.insert(l.grasp.offset);
    const double step = (l.grasp.roll + M_PI / 2) / (M_PI / grasp::kCandidateRolls);
    EXPECT_NEAR(step, std::round(step), 1e-9);
    rolls.insert(std::lround(step));
  }
  EXPECT_EQ(offsets,
            std::set<double>(grasp::kCandidateOffsets.begin(), grasp::kCandidateOffsets.end()));
  EXPECT_EQ(rolls.size(), 2u * grasp::kCandidateRolls);
  EXPECT_EQ(*rolls.begin(), 0);
  sim::CandidateOptions none;
  none.offsets.clear();
  EXPECT_THROW(label_candidates(cube, grasp::Gripper::builtin(), 1, rng, {}, none),
               core::InputError);
}

// Repeated trials leave the candidates and their first trial as they were, and share the rest.
TEST(Stability, RepeatsKeepTheCandidatesAndShareTheirTrials) {
  const auto cube = testing::box_mesh(0.05, 0.05, 0.05);
  const auto& gripper = grasp::Gripper::builtin();
  core::Rng a(7), b(7);
  const auto once = label_candidates(cube, gripper, 16, a);
  sim::CandidateOptions three;
  three.repeats = 3;
  const auto four = label_candidates(cube, gripper, 16, b, {}, three);
  ASSERT_EQ(four.size(), once.size());
  int held = 0;
  double disagreement = 0;
  for (std::size_t i = 0; i < once.size(); ++i) {
    EXPECT_TRUE(four[i].T_object_gripper.isApprox(once[i].T_object_gripper, 0));
    EXPECT_EQ(four[i].lift.outcome, once[i].lift.outcome);
    EXPECT_FALSE(once[i].held_share);
    ASSERT_TRUE(four[i].held_share);
    const double share = *four[i].held_share;
    EXPECT_NEAR(share * 4, std::round(share * 4), 1e-12);  // quarters: 4 trials
    EXPECT_TRUE(once[i].lift.stable ? share >= 0.25 : share <= 0.75) << share;
    held += once[i].lift.stable;
    disagreement += std::abs(share - once[i].lift.stable);
  }
  EXPECT_GT(held, 0);
  EXPECT_LT(held, 16);
  EXPECT_LT(disagreement / 16, 0.2);  // half a millimetre hardly matters on a 5 cm cube
  EXPECT_EQ(to_json(four[0]).at("held_share").get<double>(), *four[0].held_share);
  EXPECT_FALSE(to_json(once[0]).contains("held_share"));
  for (auto [repeats, jitter] : {std::pair{-1, 0.0005}, std::pair{2, 0.0}}) {
    sim::CandidateOptions bad;
    bad.repeats = repeats, bad.jitter = jitter;
    EXPECT_THROW(label_candidates(cube, gripper, 1, a, {}, bad), core::InputError);
  }
}

}  // namespace
}  // namespace tograsp::sim
