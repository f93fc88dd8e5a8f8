#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/grasp/planner.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/objects/generators.hpp"

namespace tograsp::grasp {
namespace {

using Eigen::Vector3d;
namespace fs = std::filesystem;

Contact contact(const Vector3d& p, const Vector3d& outward) {
  return {p, outward.normalized(), 0, 0};
}

TEST(Quality, AntipodalPairOnABoxIsForceClosureAndOneContactIsNot) {
  // A 4 cm box squeezed on two opposite faces.
  const std::vector<Contact> pair = {contact({0.02, 0, 0}, {1, 0, 0}),
                                     contact({-0.02, 0, 0}, {-1, 0, 0})};
  const Quality q = grasp_quality(pair, Vector3d::Zero(), 0.035);
  EXPECT_TRUE(q.force_closure);
  EXPECT_GT(q.epsilon, 0.0);
  EXPECT_GT(q.volume, 0.0);
  // Hard point contacts cannot resist the twist about the line through them.
  EXPECT_FALSE(grasp_quality(pair, Vector3d::Zero(), 0.035, 0.5, 8, 0.0).force_closure);
  EXPECT_FALSE(grasp_quality({pair[0]}, Vector3d::Zero(), 0.035).force_closure);
  // Without friction nothing holds.
  EXPECT_FALSE(grasp_quality(pair, Vector3d::Zero(), 0.035, 0.0).force_closure);
  // Two contacts on the same face push the same way: no closure.
  EXPECT_FALSE(
      grasp_quality({contact({0.02, 0, 0.01}, {1, 0, 0}), contact({0.02, 0, -0.01}, {1, 0, 0})},
                    Vector3d::Zero(), 0.035)
          .force_closure);
}

TEST(Quality, WrapAroundACylinderIsForceClosure) {
  std::vector<Contact> wrap;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * k / 5;
    const Vector3d n(std::cos(a), std::sin(a), 0);
    wrap.push_back(contact(0.04 * n + Vector3d(0, 0, 0.01 * k), n));
  }
  const Quality q = grasp_quality(wrap, Vector3d(0, 0, 0.02), 0.15);
  EXPECT_TRUE(q.force_closure);
  // Half a wrap (all contacts on one side) cannot hold.
  std::vector<Contact> half;
  for (int k = 0; k < 5; ++k) {
    const double a = M_PI / 2 * k / 4 - M_PI / 4;
    const Vector3d n(std::cos(a), std::sin(a), 0);
    half.push_back(contact(0.04 * n, n));
  }
  EXPECT_FALSE(grasp_quality(half, Vector3d::Zero(), 0.15).force_closure);
}

TEST(Quality, EpsilonIsInvariantToTranslationAndGrowsWithFriction) {
  const std::vector<Contact> three = {contact({0.02, 0, 0}, {1, 0, 0}),
                                      contact({-0.02, 0.01, 0}, {-1, 0, 0}),
                                      contact({0, -0.02, 0}, {0, -1, 0})};
  const Quality q = grasp_quality(three, Vector3d::Zero(), 0.035);
  std::vector<Contact> moved = three;
  const Vector3d shift(0.3, -1.2, 0.7);
  for (auto& c : moved) c.point += shift;
  const Quality qm = grasp_quality(moved, shift, 0.035);
  EXPECT_NEAR(q.epsilon, qm.epsilon, 1e-9);
  EXPECT_NEAR(q.volume, qm.volume, 1e-9);
  EXPECT_GT(grasp_quality(three, Vector3d::Zero(), 0.035, 0.8).epsilon, q.epsilon);
}

TEST(EigenGrasps, PcaOfThePosturesSpansThem) {
  const HandConfig h = builtin_hand_config();
  EXPECT_EQ(h.eigengrasps.size(), 3);
  EXPECT_GT(h.eigengrasps.explained_variance, 0.8);
  const auto& b = h.eigengrasps.basis;
  EXPECT_TRUE(
      tograsp::testing::near_matrix(b.transpose() * b, Eigen::MatrixXd::Identity(3, 3), 1e-9));
  // Every posture lies inside the amplitude box.
  for (const auto& p : h.postures) {
    const Eigen::VectorXd a = h.eigengrasps.project(p);
    EXPECT_TRUE((a.array() >= h.eigengrasps.lo.array()).all() &&
                (a.array() <= h.eigengrasps.hi.array()).all());
  }
  EXPECT_THROW(EigenGrasps::from_postures(h.postures, 0), core::InputError);
}

TEST(Rules, BuiltinRulesCoverEveryTask) {
  const auto reg = objects::CategoryRegistry::builtin();
  const Rules rules = Rules::builtin(reg);
  const auto& knife = reg.get("knife");
  const PartRule& realistic = rules.get(knife, "");
  EXPECT_TRUE(realistic.allowed[knife.part_index("handle", "t")]);
  EXPECT_FALSE(realistic.allowed[knife.part_index("blade_edge", "t")]);
  const PartRule& cut = rules.get(knife, "cut");
  EXPECT_TRUE(cut.approach.has_value());
  EXPECT_TRUE(cut.allows_approach(Vector3d(0, -1, 0)));
  EXPECT_FALSE(cut.allows_approach(Vector3d(0, 1, 0)));
  EXPECT_THROW(rules.get(knife, "stir"), core::InputError);
  const PartRule& stir = rules.get(reg.get("spoon"), "stir");
  EXPECT_TRUE(stir.allows(0, Vector3d(-0.09, 0, 0), Vector3d(-0.1, -0.02, -0.01),
                          Vector3d(0.1, 0.02, 0.01)));
  EXPECT_FALSE(
      stir.allows(0, Vector3d(0.0, 0, 0), Vector3d(-0.1, -0.02, -0.01), Vector3d(0.1, 0.02, 0.01)));
  // A rule file naming a part the category lacks is refused.
  const std::string bad = "realistic: {knife: {avoid: [bowl]}}\ntasks: {}\n";
  EXPECT_THROW(Rules::from_config(core::Config::parse(bad, "r.yaml"), reg), core::InputError);
}

class Planner : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

// Planned grasps obey their rule, the joint limits and the acceptance criteria, and the same
// seed gives the same grasps.
TEST_P(Planner, GraspsHonourTheRuleAndAreReproducible) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto rules = Rules::builtin(reg);
  const auto& cat = reg.get(GetParam().first);
  const std::string task = GetParam().second;
  core::Rng gen(31);
  const auto obj = objects::generate_object(cat, gen).mesh;
  const HandConfig h = builtin_hand_config();
  const hand::HandModel hand(h.hand_length);
  PlannerOptions opt;
  opt.per_object = 3;
  opt.max_attempts = 250;
  const PartRule& rule = rules.get(cat, task);
  const GraspPlanner planner(obj, "test", cat, rule, hand, h.eigengrasps, opt);
  core::Rng rng(5);
  PlanStats stats;
  const auto grasps = planner.plan(rng, &stats);
  ASSERT_EQ(grasps.size(), 3u) << cat.name << " " << task << ": " << stats.attempts
                               << " attempts, few contacts " << stats.few_contacts
                               << ", penetrating " << stats.penetrating << ", rule " << stats.rule
                               << ", no closure " << stats.no_closure << ", similar "
                               << stats.similar;
  const Eigen::AlignedBox3d box = geometry::bounds(obj);
  for (const auto& g : grasps) {
    EXPECT_NO_THROW(hand::HandModel::check(g.beta, "planned"));
    EXPECT_GE(g.contacts.size(), 3u);
    EXPECT_LE(g.penetration, opt.max_penetration);
    EXPECT_GT(g.epsilon, 0.0);
    EXPECT_TRUE(rule.allows_approach(g.T_object_hand.linear().col(2)));
    for (const auto& c : g.contacts) {
      EXPECT_TRUE(rule.allows(c.part, c.point, box.min(), box.max()))
          << cat.parts[c.part] << " touched under " << rule.name;
    }
    // The recorded contacts are what the planner finds again for that pose.
    double pen = 0;
    EXPECT_EQ(planner.contacts(g.T_object_hand, g.beta, &pen).size(), g.contacts.size());
    const auto back =
        grasp_from_json(nlohmann::json::parse(grasp_to_json(g, cat).dump()), cat, "t");
    EXPECT_TRUE(tograsp::testing::near_matrix(back.T_object_hand.matrix(), g.T_object_hand.matrix(),
                                              1e-12));
    EXPECT_EQ(back.contacts.size(), g.contacts.size());
  }
  // Same seed, same stream: the first grasp comes out again, bit for bit.
  opt.per_object = 1;
  const GraspPlanner once(obj, "test", cat, rule, hand, h.eigengrasps, opt);
  core::Rng again(5);
  const auto repeat = once.plan(again);
  ASSERT_EQ(repeat.size(), 1u);
  EXPECT_EQ(grasp_to_json(repeat[0], cat).dump(), grasp_to_json(grasps[0], cat).dump());
}

INSTANTIATE_TEST_SUITE_P(
    Rules, Planner,
    ::testing::Values(std::make_pair("bottle", ""), std::make_pair("bottle", "pour"),
                      std::make_pair("bottle", "handover"), std::make_pair("knife", ""),
                      std::make_pair("knife", "cut"), std::make_pair("knife", "handover"),
                      std::make_pair("spoon", ""), std::make_pair("spoon", "stir"),
                      std::make_pair("spoon", "handover")),
    [](const auto& info) {
      return std::string(info.param.first) + "_" +
             (*info.param.second ? info.param.second : "realistic");
    });

TEST(Planner, RefusesUnlabelledObjectsUnderAPartRule) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& cat = reg.get("knife");
  core::Rng gen(1);
  auto mesh = objects::generate_object(cat, gen).mesh;
  mesh.face_parts.clear();
  const HandConfig h = builtin_hand_config();
  const hand::HandModel hand;
  EXPECT_THROW(
      GraspPlanner(mesh, "x", cat, Rules::builtin(reg).get(cat, ""), hand, h.eigengrasps, {}),
      core::InputError);
}

}  // namespace
}  // namespace tograsp::grasp

namespace tograsp::grasp {
namespace {

using Eigen::Vector3d;

// A palm 2 cm above the top of a box, facing down, fingers along +y: g is the top centre,
// n = +z, s = 2 cm, and the roll from the reference x to y about the approach -z is -90 deg.
TEST(SurfaceGrasps, KnownHandAboveABox) {
  const hand::HandModel hand;
  const geometry::Mesh box = tograsp::testing::box_mesh(0.2, 0.1, 0.06);
  Eigen::Matrix3d R;
  R << Vector3d::UnitY(), Vector3d::UnitX(), -Vector3d::UnitZ();  // x = +y, y = +x, z = -z
  const Vector3d centre(0.01, -0.005, 0.03 + 0.02);
  const geometry::Pose T = geometry::make_pose(R, centre - R * palm_centre(hand));
  const SurfaceGrasp g = surface_grasp(hand, box, T);
  EXPECT_TRUE(tograsp::testing::near_matrix(g.point, Vector3d(0.01, -0.005, 0.03), 1e-9));
  EXPECT_TRUE(tograsp::testing::near_matrix(g.normal, Vector3d::UnitZ(), 1e-9));
  EXPECT_NEAR(g.offset, 0.02, 1e-9);
  EXPECT_NEAR(g.roll, -M_PI / 2, 1e-9);
  // On a side face (normal -y), zero roll means fingers along the object's z.
  EXPECT_TRUE(
      tograsp::testing::near_matrix(roll_reference(-Vector3d::UnitY()), Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(roll_of(-Vector3d::UnitY(), Vector3d::UnitZ()), 0, 1e-12);
  EXPECT_THROW(surface_grasp(hand, geometry::Mesh{}, T), core::InputError);
}

// g -> hand pose -> g is the identity, on every face and for any roll and offset; the JSON
// form round-trips and refuses a non-unit normal.
TEST(SurfaceGrasps, HandPoseRoundTrip) {
  const hand::HandModel hand;
  const geometry::Mesh box = tograsp::testing::box_mesh(0.2, 0.1, 0.06);
  core::Rng rng(12);
  for (int k = 0; k < 40; ++k) {
    SurfaceGrasp g;
    const int axis = k % 3;
    const double sign = k % 2 ? 1 : -1;
    g.normal = sign * Vector3d::Unit(axis);
    const Vector3d half(0.1, 0.05, 0.03);
    for (int a = 0; a < 3; ++a)
      g.point[a] = a == axis ? sign * half[a] : rng.uniform(-0.5, 0.5) * half[a];
    g.roll = rng.uniform(-3.1, 3.1);
    g.offset = rng.uniform(0.005, 0.04);
    const SurfaceGrasp back = surface_grasp(hand, box, hand_pose(hand, g));
    EXPECT_TRUE(tograsp::testing::near_matrix(back.point, g.point, 1e-9)) << k;
    EXPECT_TRUE(tograsp::testing::near_matrix(back.normal, g.normal, 1e-9)) << k;
    EXPECT_NEAR(back.roll, g.roll, 1e-9) << k;
    EXPECT_NEAR(back.offset, g.offset, 1e-9) << k;
    const SurfaceGrasp j = surface_grasp_from_json(to_json(g), "test");
    EXPECT_NEAR(j.roll, g.roll, 1e-12);
  }
  nlohmann::json bad = to_json(SurfaceGrasp{});
  bad["normal"] = {0, 0, 2};
  EXPECT_THROW(surface_grasp_from_json(bad, "test"), core::InputError);
  EXPECT_THROW(surface_grasp_from_json(nlohmann::json::object(), "test"), core::InputError);
}

// g -> gripper pose -> g on every face direction of a box, with rolls and offsets.
TEST(Gripper, PoseRoundTripOnABox) {
  const auto box = testing::box_mesh(0.08, 0.06, 0.1);
  core::Rng rng(9);
  const std::vector<std::pair<Vector3d, Vector3d>> faces = {
      {Vector3d(0.01, -0.01, 0.05), Vector3d::UnitZ()},
      {Vector3d(0.04, 0.01, 0.02), Vector3d::UnitX()},
      {Vector3d(-0.02, -0.03, -0.01), -Vector3d::UnitY()}};
  for (const auto& [point, normal] : faces) {
    SurfaceGrasp g;
    g.point = point, g.normal = normal;
    g.roll = rng.uniform(-3, 3), g.offset = rng.uniform(-0.02, 0.01);
    const geometry::Pose T = gripper_pose(g);
    EXPECT_TRUE(testing::near_matrix(T.linear().col(2), -normal, 1e-12));
    EXPECT_TRUE(testing::near_matrix(T.translation(), point + g.offset * normal, 1e-12));
    const SurfaceGrasp back = grasp_of_gripper(T, box);
    EXPECT_TRUE(testing::near_matrix(back.point, g.point, 1e-9));
    EXPECT_TRUE(testing::near_matrix(back.normal, g.normal, 1e-12));
    EXPECT_NEAR(back.roll, g.roll, 1e-9);
    EXPECT_NEAR(back.offset, g.offset, 1e-9);
  }
  geometry::Pose away = gripper_pose({Vector3d(0.3, 0, 0.05), Vector3d::UnitZ(), 0, 0});
  EXPECT_THROW(grasp_of_gripper(away, box), core::InputError);
}

TEST(Gripper, BuiltinAndBoxes) {
  const Gripper g = Gripper::builtin();
  EXPECT_DOUBLE_EQ(g.max_opening, 0.08);
  const auto boxes = g.boxes(0.05);
  ASSERT_EQ(boxes.size(), 3u);
  // The fingers' inner faces are the opening apart; the fingertips pad_depth / 2 beyond the TCP.
  EXPECT_NEAR(boxes[2].centre.x() - boxes[2].half.x() - (boxes[1].centre.x() + boxes[1].half.x()),
              0.05, 1e-12);
  EXPECT_NEAR(boxes[1].centre.z() + boxes[1].half.z(), g.pad_depth / 2, 1e-12);
  EXPECT_NEAR(boxes[0].centre.z() + boxes[0].half.z(), g.pad_depth / 2 - g.finger_length, 1e-12);
  EXPECT_THROW(Gripper::from_config(core::Config::parse("max_opening: 0.08\n", "t.yaml")),
               core::InputError);
  EXPECT_THROW(gripper_pose({Vector3d::Zero(), Vector3d(0, 0, 2), 0, 0}), core::InputError);
}

// The shipped configs: the Franka Hand is the builtin, the Robotiq 2F-140 opens 140 mm and has
// its own folders; a model made for one gripper is refused for the other, and a record without
// a gripper counts as the builtin's.
TEST(Gripper, ConfigsFoldersAndRecords) {
  const fs::path configs = TOGRASP_CONFIGS;
  const Gripper franka = Gripper::load(configs / "gripper.yaml");
  EXPECT_EQ(franka.to_json(), Gripper::builtin().to_json());
  EXPECT_EQ(Gripper::load("").name, "franka-hand");
  const Gripper wide = Gripper::load(configs / "gripper-robotiq-2f-140.yaml");
  EXPECT_EQ(wide.name, "robotiq-2f-140");
  EXPECT_DOUBLE_EQ(wide.max_opening, 0.14);
  EXPECT_EQ(franka.folder("togs"), "togs");
  EXPECT_EQ(wide.folder("togs"), "togs-robotiq-2f-140");
  EXPECT_NO_THROW(franka.check_same(nullptr, "old"));
  EXPECT_NO_THROW(wide.check_same(wide.to_json(), "m"));
  EXPECT_THROW(wide.check_same(nullptr, "old"), core::InputError);
  EXPECT_THROW(franka.check_same(wide.to_json(), "m"), core::InputError);
  auto moved = wide.to_json();
  moved["max_opening"] = 0.12;  // same name, other sizes
  EXPECT_THROW(wide.check_same(moved, "m"), core::InputError);
  EXPECT_THROW(Gripper::load(configs / "missing.yaml"), core::InputError);
  EXPECT_THROW(Gripper::from_config(core::Config::parse(
                   "name: Big Gripper\nmax_opening: 0.08\nfinger_length: 0.045\n"
                   "finger_width: 0.02\nfinger_thickness: 0.01\npad_depth: 0.015\n"
                   "palm: [0.06, 0.2, 0.05]\nmax_force: 70\n",
                   "t.yaml")),
               core::InputError);
}

}  // namespace
}  // namespace tograsp::grasp
