#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <set>
#include <thread>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/nets/tog_data.hpp"

namespace tograsp::nets {
namespace {

using Eigen::Vector3d;

geometry::VoxelGrid cube_grid() {
  const auto frame =
      geometry::fit_frame(Eigen::AlignedBox3d(Vector3d::Constant(-0.05), Vector3d::Constant(0.05)));
  return geometry::voxelize_solid(testing::box_mesh(0.1, 0.06, 0.04), frame);
}

TEST(Tog, VoxelDropoutRemovesHalfTheOccupiedVoxelsOnly) {
  std::vector<float> x(20000, 0.f);
  for (std::size_t i = 0; i < x.size(); i += 2) x[i] = 1.f;
  const auto y = drop_voxels(x, 0.5, 7);
  int kept = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] == 0.f) {
      EXPECT_EQ(y[i], 0.f);
    }
    kept += y[i] == 1.f;
  }
  EXPECT_NEAR(kept, 5000, 250);  // 5 standard deviations
}

// A cap keeps a random subset of each object's and task's grasps: every kept grasp is one of
// the object's, none twice, lists under the cap untouched, and 0 keeps all.
TEST(Tog, CapKeepsARandomSubsetOfEachObjectsGrasps) {
  TaskGrasps grasps;
  for (int i = 0; i < 100; ++i) {
    grasp::SurfaceGrasp g;
    g.offset = i;
    grasps["spoon/a"]["stir"].push_back(g);
    if (i < 3) grasps["spoon/b"]["stir"].push_back(g);
  }
  TaskGrasps all = grasps;
  core::Rng rng(3);
  cap_task_grasps(all, 0, rng);
  EXPECT_EQ(all["spoon/a"]["stir"].size(), 100u);
  cap_task_grasps(grasps, 10, rng);
  ASSERT_EQ(grasps["spoon/a"]["stir"].size(), 10u);
  EXPECT_EQ(grasps["spoon/b"]["stir"].size(), 3u);
  std::set<double> kept;
  for (const auto& g : grasps["spoon/a"]["stir"]) kept.insert(g.offset);
  EXPECT_EQ(kept.size(), 10u);
  EXPECT_GE(*kept.rbegin(), 10.0);  // not the first ten: a shuffle, not a truncation
  EXPECT_THROW(cap_task_grasps(grasps, -1, rng), core::InputError);
}

// The local view reads the grid where the gripper is: a 30 x 100 x 100 mm box, the Franka Hand
// on its top face with its TCP 20 mm inside, closing along x (roll 0) and then along y (roll
// 90 degrees). A point is occupied when it lies in the box; those within two voxels of a face
// are left out (trilinear sampling blurs them).
TEST(Tog, LocalViewReadsTheGridBetweenTheFingers) {
  const Vector3d half(0.015, 0.05, 0.05);
  const auto frame = geometry::fit_frame(Eigen::AlignedBox3d(-half, half));
  const auto grid = geometry::voxelize_solid(testing::box_mesh(0.03, 0.1, 0.1), frame);
  const auto gripper = grasp::Gripper::builtin();
  for (const double roll : {0.0, M_PI / 2}) {
    grasp::SurfaceGrasp g;
    g.point = Vector3d(0, 0, 0.05), g.normal = Vector3d::UnitZ(), g.roll = roll, g.offset = -0.02;
    const auto view = local_view(grid, grasp_features(g, frame), gripper);
    ASSERT_EQ(view.points.size(), view.values.size());
    ASSERT_EQ(view.points.size(), 16u * 4 * 8);
    const geometry::Pose T = grasp::gripper_pose(g);
    int inside = 0, outside = 0;
    for (std::size_t k = 0; k < view.points.size(); ++k) {
      const Vector3d q = T * view.points[k];
      const double margin = ((half - q.cwiseAbs()).minCoeff());
      if (std::abs(margin) < 2 * frame.voxel_size) continue;
      (margin > 0 ? inside : outside)++;
      EXPECT_NEAR(view.values[k], margin > 0 ? 1.f : 0.f, 1e-4) << k << " roll " << roll;
    }
    EXPECT_GT(inside, 40);
    EXPECT_GT(outside, 40);
  }
}

TEST(Tog, GraspFeaturesAreRelativeToTheGrid) {
  const auto grid = cube_grid();
  grasp::SurfaceGrasp g;
  g.point = Vector3d::Zero();
  g.normal = Vector3d::UnitX();
  g.roll = M_PI / 2;
  g.offset = -0.01;
  const auto f = grasp_features(g, grid.frame);
  const double side = grid.frame.n * grid.frame.voxel_size;
  EXPECT_NEAR(f[0], 0, 1e-6);
  EXPECT_NEAR(f[3], 1, 1e-6);
  EXPECT_NEAR(f[6], 0, 1e-6);
  EXPECT_NEAR(f[7], 1, 1e-6);
  EXPECT_NEAR(f[8], -0.02 / side, 1e-6);
  EXPECT_NEAR(f[9], -0.1, 1e-6);
  EXPECT_NEAR(f[10], side * 10, 1e-6);
}

// The same occupancy at two metric scales, the same grasps in grid coordinates: only the size
// input tells them apart. TOG-S learns "stable when small" and scores the two apart.
TEST(Tog, StabilityKnowsTheGridsSize) {
  testing::TempDir dir;
  TogData d;
  d.grids = {cube_grid(), cube_grid()};
  d.grids[1].frame.voxel_size *= 2.5;
  d.grids[1].frame.origin *= 2.5;
  d.objects = {"bottle/small", "bottle/large"}, d.categories = {"bottle", "bottle"};
  for (int object = 0; object < 2; ++object)
    for (int i = 0; i < 32; ++i) {
      grasp::SurfaceGrasp g;
      g.point = Vector3d(0.002 * (i % 8) - 0.008, 0.002 * (i / 8), 0.02) * (object ? 2.5 : 1.0);
      g.normal = Vector3d::UnitZ();
      g.roll = 0.2 * i;
      d.samples.push_back(
          {object, grasp_features(g, d.grids[object].frame), -1, object ? 0.f : 1.f});
    }
  EXPECT_NEAR(d.samples[0].g[0], d.samples[32].g[0], 1e-5);  // same place in the grid
  TogTrainOptions o;
  o.out = dir / "m";
  o.epochs = 20, o.batch_size = 16, o.grasps_per_object = 8, o.voxel_dropout = 0;
  o.learning_rate = 5e-3;
  o.gripper = {{"name", "test-gripper"}};
  train_tog(TogKind::kStability, d, nullptr, {}, {{"bottle", {"pour"}}}, o);
  const TogModel m(dir / "m");
  EXPECT_EQ(m.gripper(), o.gripper);  // recorded for the refusal of another gripper
  std::vector<GraspFeatures> small, large;
  for (const auto& s : d.samples) (s.object ? large : small).push_back(s.g);
  const auto ps = m.score(m.encode(d.grids[0]), small, -1);
  const auto pl = m.score(m.encode(d.grids[1]), large, -1);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    EXPECT_GT(ps[i], 0.7f) << i;
    EXPECT_LT(pl[i], 0.3f) << i;
  }
  // The ablation (--no-size) cannot tell them apart: the same score at both scales.
  o.out = dir / "no-size";
  o.size_input = false;
  o.epochs = 2;
  train_tog(TogKind::kStability, d, nullptr, {}, {{"bottle", {"pour"}}}, o);
  // No validation data: the log says none (null), never the training loss under its name.
  const std::string log = core::read_file(dir / "no-size" / "metrics.jsonl");
  EXPECT_NE(log.find("\"val_loss\":null"), std::string::npos) << log;
  const TogModel blind(dir / "no-size");
  const auto bs = blind.score(blind.encode(d.grids[0]), small, -1);
  const auto bl = blind.score(blind.encode(d.grids[1]), large, -1);
  for (std::size_t i = 0; i < bs.size(); ++i) EXPECT_FLOAT_EQ(bs[i], bl[i]) << i;
}

// A model trained for one epoch: its cached scoring equals the plain forward pass, and its
// task lookup refuses unknown tasks and categories.
TEST(Tog, CachedScoringEqualsTheForwardPass) {
  testing::TempDir dir;
  TogData d;
  d.grids.push_back(cube_grid());
  d.objects = {"knife/k"};
  d.categories = {"knife"};
  for (int i = 0; i < 16; ++i) {
    grasp::SurfaceGrasp g;
    g.point = Vector3d(0.01 * (i % 5) - 0.02, 0, 0.02);
    g.roll = 0.3 * i;
    d.samples.push_back({0, grasp_features(g, d.grids[0].frame), i % 2, i % 3 == 0 ? 1.f : 0.f});
  }
  TogTrainOptions o;
  o.out = dir / "model";
  o.epochs = 1;
  o.batch_size = 8;
  train_tog(TogKind::kTask, d, nullptr, {"cut", "handover"}, {{"knife", {"cut", "handover"}}}, o);
  EXPECT_THROW(train_tog(TogKind::kTask, d, nullptr, {"cut", "handover"},
                         {{"knife", {"cut", "handover"}}}, o),
               core::InputError);  // exists, no --resume
  const TogModel m(dir / "model");
  EXPECT_EQ(m.kind(), TogKind::kTask);
  const int cut = m.task_index("knife", "cut");
  std::vector<GraspFeatures> grasps;
  for (const auto& s : d.samples) grasps.push_back(s.g);
  const auto cached = m.score(m.encode(d.grids[0]), grasps, cut);
  const auto plain = m.forward(d.grids[0], grasps, cut);
  ASSERT_EQ(cached.size(), plain.size());
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_NEAR(cached[i], plain[i], 1e-5);
    EXPECT_GT(plain[i], 0.f);
    EXPECT_LT(plain[i], 1.f);
  }
  EXPECT_THROW(m.task_index("knife", "pour"), core::InputError);
  EXPECT_THROW(m.task_index("mug", "cut"), core::InputError);
  geometry::VoxelGrid small(geometry::GridFrame{32, Vector3d::Zero(), 0.01});
  EXPECT_THROW(m.encode(small), core::InputError);
  const auto metrics = evaluate_tog(m, d);
  EXPECT_EQ(metrics.samples, 16);
  EXPECT_EQ(metrics.positives, 6);
  EXPECT_GE(metrics.auc, 0.0);
  EXPECT_LE(metrics.auc, 1.0);
  // One grid, two tasks: two groups, each with positives; the best-scored of each task's
  // samples is a positive or not by the model's own scores.
  EXPECT_EQ(metrics.groups, 2);
  EXPECT_EQ(metrics.groups_with_positive, 2);
  // Calibration: the accepted ones (output >= 0.5) and their mean label recounted from the
  // forward passes too.
  int top = 0, accepted = 0;
  double held = 0;
  for (int t = 0; t < 2; ++t) {
    std::vector<GraspFeatures> of_task;
    std::vector<float> labels;
    for (const auto& s : d.samples)
      if (s.task == t) of_task.push_back(s.g), labels.push_back(s.label);
    const auto p = m.forward(d.grids[0], of_task, t);
    top += labels[std::max_element(p.begin(), p.end()) - p.begin()] > 0.5f;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i] >= 0.5f) ++accepted, held += labels[i];
  }
  EXPECT_EQ(metrics.top_positive, top);
  // Every sample in one bin, each bin's mean probability a probability.
  ASSERT_EQ(metrics.reliability.size(), static_cast<std::size_t>(kReliabilityBins));
  int binned = 0;
  for (const auto& b : metrics.reliability) {
    binned += b.n;
    if (b.n) {
      EXPECT_GE(b.predicted, 0.0);
      EXPECT_LE(b.predicted, 1.0);
    }
  }
  EXPECT_EQ(binned, 16);
  EXPECT_EQ(metrics.above_threshold, accepted);
  if (accepted) {
    EXPECT_NEAR(metrics.precision, held / accepted, 1e-6);
  }
}

TEST(Tog, PriorCorrectionDividesTheOddsByTheWeight) {
  EXPECT_FLOAT_EQ(prior_corrected(0.5f, 3), 0.25f);  // odds 1 -> 1/3
  EXPECT_FLOAT_EQ(prior_corrected(0.9f, 9), 0.5f);   // odds 9 -> 1
  EXPECT_FLOAT_EQ(prior_corrected(0.3f, 1), 0.3f);
  EXPECT_FLOAT_EQ(prior_corrected(1.f, 6.86), 1.f);
  EXPECT_FLOAT_EQ(prior_corrected(0.f, 6.86), 0.f);
  EXPECT_LT(prior_corrected(0.6f, 6), prior_corrected(0.61f, 6));  // the order is kept
}

// A TOG-S with the local view: cached scoring equals the forward pass there too, the checkpoint
// carries the gripper's crop, and TOG-T refuses the option.
TEST(Tog, LocalViewModelScoresAsItsForwardPass) {
  testing::TempDir dir;
  TogData d;
  d.grids.push_back(cube_grid());
  d.objects = {"bottle/b"}, d.categories = {"bottle"};
  for (int i = 0; i < 16; ++i) {
    grasp::SurfaceGrasp g;
    g.point = Vector3d(0.01 * (i % 5) - 0.02, 0, 0.02);
    g.roll = 0.3 * i, g.offset = -0.002 * (i % 4);
    d.samples.push_back({0, grasp_features(g, d.grids[0].frame), -1, i % 3 == 0 ? 1.f : 0.f});
  }
  TogTrainOptions o;
  o.out = dir / "togs";
  o.epochs = 1, o.batch_size = 8, o.learning_rate = 1e-2;
  o.local_crop = grasp::Gripper::builtin();
  EXPECT_THROW(train_tog(TogKind::kTask, d, nullptr, {"pour"}, {{"bottle", {"pour"}}}, o),
               core::InputError);
  train_tog(TogKind::kStability, d, nullptr, {}, {{"bottle", {"pour"}}}, o);
  EXPECT_EQ(nlohmann::json::parse(core::read_file(dir / "togs" / "tog.pt.json"))["local_crop"],
            true);
  const TogModel m(dir / "togs");
  // 6 positives of 16 weighted 10 / 6, recorded for the robot side's ranking.
  EXPECT_DOUBLE_EQ(m.positive_weight(), 10.0 / 6);
  EXPECT_DOUBLE_EQ(tog_positive_weight(dir / "togs"), 10.0 / 6);
  std::vector<GraspFeatures> grasps;
  for (const auto& s : d.samples) grasps.push_back(s.g);
  const auto cached = m.score(m.encode(d.grids[0]), grasps, -1);
  const auto plain = m.forward(d.grids[0], grasps, -1);
  ASSERT_EQ(cached.size(), plain.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_NEAR(cached[i], plain[i], 1e-5);
  // The view matters: the same grasps on an empty grid score otherwise.
  const auto f = m.encode(d.grids[0]);
  auto blank = f;
  std::fill(blank.grid.begin(), blank.grid.end(), 0.f);
  const auto p = m.score(blank, grasps, -1);
  double moved = 0;
  for (std::size_t i = 0; i < p.size(); ++i) moved += std::abs(p[i] - cached[i]);
  EXPECT_GT(moved, 1e-3);
  // Features without the occupancy (not encode()'s) are refused, not read past their end.
  auto bare = f;
  bare.grid.clear();
  EXPECT_THROW(m.score(bare, grasps, -1), core::InputError);
}

// A free TCP port on localhost (bound and released; the store binds it again at once).
int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

TEST(Tog, TwoRanksTrainAsOneOnTheSameGlobalBatch) {
  testing::TempDir dir;
  TogData d;
  d.grids = {cube_grid()};
  d.objects = {"knife/k"}, d.categories = {"knife"};
  for (int i = 0; i < 20; ++i) {  // 3 batches of 8, 8 and 4
    grasp::SurfaceGrasp g;
    g.point = Vector3d(0.004 * i - 0.04, 0, 0.02);
    g.roll = 0.3 * i;
    d.samples.push_back({0, grasp_features(g, d.grids[0].frame), -1, i % 3 == 0 ? 1.f : 0.f});
  }
  TogTrainOptions o;
  o.epochs = 2, o.batch_size = 8, o.voxel_dropout = 0;
  o.out = dir / "one";
  train_tog(TogKind::kStability, d, nullptr, {}, {{"knife", {"cut"}}}, o);
  const std::string store = "127.0.0.1:" + std::to_string(free_port());
  std::vector<std::thread> ranks;
  std::vector<std::string> errors(2);
  for (int r = 0; r < 2; ++r)
    ranks.emplace_back([&, r] {
      TogTrainOptions p = o;
      p.out = dir / (r == 0 ? "two" : "rank1");
      p.dist = {2, r, store};
      try {
        train_tog(TogKind::kStability, d, nullptr, {}, {{"knife", {"cut"}}}, p);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  for (auto& t : ranks) t.join();
  ASSERT_EQ(errors[0], "");
  ASSERT_EQ(errors[1], "");
  EXPECT_FALSE(std::filesystem::exists(dir / "rank1" / "tog.pt"));  // rank 0 alone writes
  const TogModel one(dir / "one"), two(dir / "two");
  std::vector<GraspFeatures> g;
  for (const auto& s : d.samples) g.push_back(s.g);
  const auto a = one.forward(d.grids[0], g, -1), b = two.forward(d.grids[0], g, -1);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-4) << i;
  EXPECT_THROW((DistOptions{2, 2, store}).check(), core::InputError);
  EXPECT_THROW((DistOptions{2, 0, "nohost"}).check(), core::InputError);
}

}  // namespace
}  // namespace tograsp::nets
