#include <gtest/gtest.h>

#include <algorithm>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/objects/part_boxes.hpp"
#include "tograsp/sim/stability.hpp"

namespace {

using namespace tograsp;

TEST(Wilson, MatchesTheClosedForm) {
  // Reference values of the 95 % Wilson score interval.
  auto [lo, hi] = eval::wilson(5, 10);
  EXPECT_NEAR(lo, 0.2366, 1e-3);
  EXPECT_NEAR(hi, 0.7634, 1e-3);
  std::tie(lo, hi) = eval::wilson(0, 10);
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_NEAR(hi, 0.2775, 1e-3);
  std::tie(lo, hi) = eval::wilson(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
}

TEST(LabelParts, BoxesAlongAnAxisThenTheRest) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& knife = reg.get("knife");
  auto mesh = tograsp::testing::box_mesh(0.2, 0.02, 0.01);  // x from -0.1 to 0.1
  objects::label_parts(mesh, knife, {{"handle", 0, 0.0, 0.4}}, "blade_edge", "test");
  ASSERT_EQ(mesh.face_parts.size(), mesh.faces.size());
  const int handle = 0, edge = 2;
  ASSERT_EQ(mesh.part_names[handle], "handle");
  ASSERT_EQ(mesh.part_names[edge], "blade_edge");
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const double x = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]).x() / 3;
    EXPECT_EQ(mesh.face_parts[f], x <= -0.1 + 0.4 * 0.2 ? handle : edge) << f;
  }
  EXPECT_THROW(objects::label_parts(mesh, knife, {{"lid", 0, 0, 1}}, "handle", "test"),
               core::InputError);
}

// A 3 mm thin handle, 10 mm wide across the closing axis, the TCP 5 mm below its middle: the
// ray at the TCP passes under it, a pad's upper rays meet it.
TEST(FingersOnTask, TheFingersRaysMeetAThinHandle) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& knife = reg.get("knife");
  // Two 10 cm boxes end to end, so that no face spans both parts.
  auto mesh =
      geometry::box_mesh(Eigen::Vector3d(-0.05, 0, 0), Eigen::Vector3d(0.05, 0.005, 0.0015));
  const auto blade =
      geometry::box_mesh(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.05, 0.005, 0.0015));
  const int n = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), blade.vertices.begin(), blade.vertices.end());
  for (auto f : blade.faces) mesh.faces.push_back({f[0] + n, f[1] + n, f[2] + n});
  objects::label_parts(mesh, knife, {{"handle", 0, 0.0, 0.5}}, "blade_edge", "test");
  const auto rules = grasp::Rules::builtin(reg);
  const auto& cut = rules.get(knife, "cut");
  const auto& handover = rules.get(knife, "handover");
  const auto gripper = grasp::Gripper::builtin();
  const auto box = geometry::bounds(mesh);
  // Approach along -z (the gripper's z down), closing along the object's y, over the handle.
  geometry::Pose T = geometry::Pose::Identity();
  T.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  T.translation() << -0.05, 0, -0.005;
  EXPECT_TRUE(eval::fingers_on_task(mesh, T, cut, gripper, box));
  EXPECT_FALSE(eval::fingers_on_task(mesh, T, handover, gripper, box));
  // Each finger meets the handle on its own side of it (y -5 mm, then +5 mm).
  const int handle = knife.part_index("handle", "test");
  const auto contacts = eval::finger_contacts(mesh, T, gripper);
  for (const auto& c : contacts) EXPECT_EQ(c.part, handle);
  EXPECT_NEAR(contacts[0].point.y(), -0.005, 1e-9);
  EXPECT_NEAR(contacts[1].point.y(), 0.005, 1e-9);
  T.translation().x() = 0.05;  // over the blade
  EXPECT_FALSE(eval::fingers_on_task(mesh, T, cut, gripper, box));
  for (const auto& c : eval::finger_contacts(mesh, T, gripper))
    EXPECT_EQ(c.part, knife.part_index("blade_edge", "test"));
  EXPECT_TRUE(eval::fingers_on_task(mesh, T, handover, gripper, box));
  // The pads entirely below it: the fingers above their pads meet it (the lift trial's fingers
  // hold with their whole inner face), so the Franka Hand's 45 mm fingers do, on the handle.
  T.translation() << -0.05, 0, -0.02;
  EXPECT_TRUE(eval::fingers_on_task(mesh, T, cut, gripper, box));
  T.translation().z() = -0.05;  // the whole finger past it
  EXPECT_FALSE(eval::fingers_on_task(mesh, T, cut, gripper, box));
  T.translation().z() = 0.02;  // the fingertips short of it
  EXPECT_FALSE(eval::fingers_on_task(mesh, T, cut, gripper, box));
}

TEST(ExecutionMarkdown, CountsSuccessOnlyWhenHeldOnTheTaskParts) {
  std::vector<eval::Trial> trials;
  for (int i = 0; i < 4; ++i) {
    eval::Trial t{"k", "knife", "procedural", "cut", "ours", i, true, i < 3, i < 2, "held", 0, 0};
    trials.push_back(t);
  }
  const auto md = eval::execution_markdown(trials);
  // 4 trials, 4 chosen, 3 held, 2 on the handle, 2 successes = 50 %.
  EXPECT_NE(md.find("| procedural | knife | cut | ours | 4 | 4 | 3 | 2 | 50 % |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| procedural | all | all | ours | 4 |"), std::string::npos) << md;
}

// Robust figures: each view's share of successes averaged over the views, the headline set by
// the robust oracle, held and success when chosen over the views with a grasp.
TEST(ExecutionMarkdown, RobustFiguresAverageTheViewsShares) {
  std::vector<eval::Trial> trials;
  const int successes[] = {8, 4, 0}, oracle[] = {8, 8, 4};
  for (int v = 0; v < 3; ++v) {
    eval::Trial t{"k", "knife", "procedural", "cut", "ours", v, v < 2, false, false, "", 0, 0};
    t.robust_trials = 8, t.robust_held = v < 2 ? 8 : 0, t.robust_success = successes[v];
    trials.push_back(t);
    eval::Trial o{"k", "knife", "procedural", "cut", "oracle", v, true, true, true, "", 0, 0};
    o.robust_trials = 8, o.robust_held = o.robust_success = oracle[v];
    trials.push_back(o);
  }
  const auto md = eval::execution_markdown(trials);
  // Ours: (1 + 0.5 + 0) / 3 = 50 %; the oracle (1 + 1 + 0.5) / 3 = 83 %: headline.
  EXPECT_NE(md.find("| procedural | knife | cut | 3 | yes | 50 % | 83 % |"), std::string::npos)
      << md;
  // sd of (1, 0.5, 0) is 0.5: 50 +- 1.96 * 0.5 / sqrt(3) = 50 +- 57 %, clipped; 60 % of the
  // oracle's; chosen in views 0 and 1: held 100 %, success 75 %.
  EXPECT_NE(md.find("| procedural | headline | ours | 3 | 50 % | 0–100 % | 60 % | 100 % | 75 % |"),
            std::string::npos)
      << md;
}

TEST(ExecutionMarkdown, TheOracleSplitsFailuresAndSetsTheHeadline) {
  std::vector<eval::Trial> trials;
  // Spoon / stir: the oracle holds in 2 of 3 views (67 %: headline), ours fails in views 1, 2.
  // Spoon / handover: the oracle holds in 1 of 3 (not headline).
  for (int v = 0; v < 3; ++v) {
    trials.push_back({"s", "spoon", "procedural", "stir", "ours", v, true, v == 0, true, "", 0, 0});
    trials.push_back(
        {"s", "spoon", "procedural", "stir", "oracle", v, true, v < 2, v < 2, "", 0, 0});
    trials.push_back(
        {"s", "spoon", "procedural", "handover", "ours", v, false, false, false, "", 0, 0});
    trials.push_back(
        {"s", "spoon", "procedural", "handover", "oracle", v, true, v == 0, v == 0, "", 0, 0});
  }
  const auto md = eval::execution_markdown(trials);
  EXPECT_NE(md.find("| procedural | spoon | stir | 3 | yes | 33 % | 67 % |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| procedural | spoon | handover | 3 | no | 0 % | 33 % |"), std::string::npos)
      << md;
  // Ours on the headline (stir): 1 of 3, half the oracle's 2.
  EXPECT_NE(md.find("| procedural | headline | ours | 3 | 33 % | 6–79 % | 50 % |"),
            std::string::npos)
      << md;
  // Stir's failures: view 1 not chosen (the oracle held), view 2 no good candidate.
  EXPECT_NE(
      md.find(
          "| procedural | spoon | stir | ours | 3 | 3 | 1 | 3 | 33 % | 6–79 % | 33 % | 1 | 1 |"),
      std::string::npos)
      << md;
  EXPECT_NE(
      md.find(
          "| procedural | spoon | handover | ours | 3 | 0 | 0 | 0 | 0 % | 0–56 % | – | 2 | 1 |"),
      std::string::npos)
      << md;
}

// The pruned search picks what executing every candidate in full picks (the first of the most
// successes above the floor), on random outcomes and floors, with fewer executions.
TEST(RobustPick, PicksAsTheFullSearchWithFewerExecutions) {
  core::Rng rng(11);
  int executed = 0, full = 0;
  for (int round = 0; round < 200; ++round) {
    const int draws = 8, n = rng.uniform_int(0, 12), floor = rng.uniform_int(-1, draws);
    const double p = rng.uniform();
    std::vector<std::vector<bool>> ok(static_cast<std::size_t>(n));
    for (auto& row : ok)
      for (int d = 0; d < draws; ++d) row.push_back(rng.bernoulli(p));
    int best = floor, index = -1;
    for (int i = 0; i < n && best < draws; ++i) {
      const int s = static_cast<int>(std::count(ok[i].begin(), ok[i].end(), true));
      full += draws;
      if (s > best) best = s, index = i;
    }
    const auto pick = eval::robust_pick(floor, ok.size(), draws, [&](std::size_t i, int d) {
      return static_cast<bool>(ok[i][static_cast<std::size_t>(d)]);
    });
    ASSERT_EQ(pick.index, index) << round;
    if (index >= 0) {
      ASSERT_EQ(pick.successes, best) << round;
    }
    executed += pick.executed;
  }
  EXPECT_LT(executed, full);
}

// One procedural spoon (seed 3) for the benchmark's runs with the release models.
eval::BenchObject test_spoon(const objects::CategoryRegistry& reg) {
  core::Rng rng(3);
  return {"spoon_t", "spoon", "procedural", objects::generate_object(reg.get("spoon"), rng).mesh};
}

// The release models on one procedural spoon: the oracle is at least every method on each view,
// and what it marks held is held again when executed alone.
TEST(Execution, TheOracleBoundsEveryMethodAndItsGraspHoldsAgain) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto spoon = test_spoon(reg);
  eval::ExecutionOptions o;
  o.views = 2, o.oracle_sample = 60;
  const auto trials =
      eval::run_execution({spoon}, reg, grasp::Rules::builtin(reg), TOGRASP_MODELS_DIR, o);
  ASSERT_EQ(trials.size(), 2u * 2u * eval::kMethods.size());  // tasks x views x methods
  const sim::LiftTrial lift(spoon.mesh, o.gripper);
  int oracle_held = 0, chosen = 0, robust_best = 0;
  for (const auto& t : trials) {
    chosen += t.selected && t.method != "oracle";
    if (t.method != "oracle") continue;
    for (const auto& m : trials) {
      if (m.task == t.task && m.view == t.view) {
        EXPECT_GE(t.held && t.on_task, m.held && m.on_task) << m.method << " " << t.task;
      }
    }
    if (t.held) {
      ++oracle_held;
      EXPECT_TRUE(lift.run(t.T_object_gripper).stable) << t.task << " " << t.view;
    }
    // The robust oracle on the methods' draws bounds each method's robust success there.
    EXPECT_EQ(t.robust_trials, o.trials);
    for (const auto& m : trials)
      if (m.task == t.task && m.view == t.view && m.method != "oracle") {
        EXPECT_EQ(m.robust_trials, o.trials);
        EXPECT_LE(m.robust_success, m.robust_held);
        EXPECT_GE(t.robust_selection, m.robust_success) << m.method << " " << t.task;
      }
    robust_best = std::max(robust_best, t.robust_success);
  }
  EXPECT_GT(chosen, 0);
  EXPECT_GT(oracle_held, 0);  // stir's handle end can be held
  EXPECT_GT(robust_best, 0);
}

// The study keeps each studied view's points in the true object frame, where the candidates'
// poses are: on the object (within the depth noise of its bounds), one set per task and view.
TEST(Execution, TheStudysViewPointsLieOnTheObject) {
  const auto reg = objects::CategoryRegistry::builtin();
  const auto spoon = test_spoon(reg);
  eval::ExecutionOptions o;
  o.views = 1, o.oracle_sample = 20;
  o.trials = 1, o.oracle_shortlist = 0;  // the robust figures are not this test's
  std::vector<eval::StudyCandidate> study;
  std::vector<eval::StudyView> views;
  o.study = &study, o.study_views = &views;
  eval::run_execution({spoon}, reg, grasp::Rules::builtin(reg), TOGRASP_MODELS_DIR, o);
  ASSERT_EQ(views.size(), 2u);  // stir and handover, one view each
  ASSERT_FALSE(study.empty());
  auto box = geometry::bounds(spoon.mesh);
  box.min().array() -= 0.005, box.max().array() += 0.005;
  for (const auto& v : views) {
    EXPECT_EQ(v.object, "spoon_t");
    ASSERT_GT(v.points.size(), 100u) << v.task;
    ASSERT_EQ(v.points.size(), v.normals.size());
    int inside = 0;
    for (std::size_t i = 0; i < v.points.size(); ++i) {
      inside += box.contains(v.points[i]);
      EXPECT_NEAR(v.normals[i].norm(), 1.0, 1e-6);
    }
    EXPECT_GE(inside, static_cast<int>(0.99 * static_cast<double>(v.points.size()))) << v.task;
  }
}

// View labels: the bench's views of a knife on its rest, their grids, and feasible candidates
// lifted on the true mesh; the same seed gives the same labels, each candidate on its grid.
TEST(LabelViews, EachViewsCandidatesLieOnItsGridAndRepeat) {
  const auto reg = objects::CategoryRegistry::builtin();
  core::Rng rng(5);
  const eval::BenchObject knife{"knife_v", "knife", "procedural",
                                objects::generate_object(reg.get("knife"), rng).mesh};
  eval::ExecutionOptions o;
  o.views = 2;
  const auto views = eval::label_views(knife, o, 24);
  ASSERT_EQ(views.size(), 2u);
  int held = 0;
  for (const auto& v : views) {
    EXPECT_GT(v.grid.count(), 100u);
    ASSERT_FALSE(v.labels.empty());
    EXPECT_LE(v.labels.size(), 24u);
    const double side = v.grid.n() * v.grid.frame.voxel_size;
    for (const auto& l : v.labels) {
      const Eigen::Vector3d q = (l.g.point - v.grid.frame.origin) / side;
      EXPECT_TRUE(q.minCoeff() >= 0 && q.maxCoeff() <= 1) << q.transpose();
      EXPECT_EQ(l.stable, l.outcome == "held") << l.outcome;
      held += l.stable;
    }
  }
  EXPECT_GT(held, 0);
  const auto again = eval::label_views(knife, o, 24);
  ASSERT_EQ(again.size(), views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    ASSERT_EQ(again[v].labels.size(), views[v].labels.size());
    EXPECT_EQ(again[v].grid.occupancy, views[v].grid.occupancy);
    for (std::size_t i = 0; i < views[v].labels.size(); ++i) {
      EXPECT_EQ(again[v].labels[i].stable, views[v].labels[i].stable);
      EXPECT_TRUE(tograsp::testing::near_matrix(again[v].labels[i].g.point,
                                                views[v].labels[i].g.point, 1e-12));
    }
  }
  // The views alone: the same grids and points, no candidates.
  const auto bare = eval::label_views(knife, o, 0);
  ASSERT_EQ(bare.size(), views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    EXPECT_TRUE(bare[v].labels.empty());
    EXPECT_EQ(bare[v].grid.occupancy, views[v].grid.occupancy);
    EXPECT_EQ(bare[v].points, views[v].points);
  }
  TOGRASP_EXPECT_THROW_MSG(eval::label_views(knife, o, -1), core::InputError, "at least 0");
}

// A knife whose handle is 10 mm thick lying flat on the table (no rest): every fixed offset puts
// the fingertips through the table; the offsets chosen from the table's height make cutting
// grasps on the handle that the oracle finds held. (8 mm: held in 1 view of 4 since the
// fingers squeeze with the full force, the pads' lower capsule at the widest line.)
TEST(Execution, ATenMillimetreHandleFlatOnTheTableIsHeld) {
  const auto reg = objects::CategoryRegistry::builtin();
  core::Rng rng(4);
  const auto flat = eval::flatten_handle(
      {"knife", "knife", "procedural", objects::generate_object(reg.get("knife"), rng).mesh},
      0.010);
  eval::ExecutionOptions o;
  o.views = 4, o.oracle_sample = 60;     // flat: not on the rest knives go on
  o.trials = 1, o.oracle_shortlist = 0;  // the robust figures are not this test's
  const auto oracle_cut = [&](const eval::ExecutionOptions& options) {
    int n = 0;
    for (const auto& t :
         eval::run_execution({flat}, reg, grasp::Rules::builtin(reg), TOGRASP_MODELS_DIR, options))
      n += t.method == "oracle" && t.task == "cut" && t.held && t.on_task;
    return n;
  };
  EXPECT_GE(oracle_cut(o), 3);
  o.candidates.table_offsets = false;  // the fixed offsets alone
  EXPECT_EQ(oracle_cut(o), 0);
}

}  // namespace
