#include <gtest/gtest.h>
#include <torch/torch.h>

#include <functional>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/nets/hops.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_losses.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/objects/generators.hpp"

namespace tograsp::nets {
namespace {

torch::Tensor to_tensor(const Eigen::Matrix3d& m) {
  auto t = torch::empty({1, 3, 3}, torch::kFloat64);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[0][r][c] = m(r, c);
  return t;
}

TEST(Hops, SixDRotationsAreRotations) {
  torch::manual_seed(0);
  const auto r = rotation_from_6d(torch::randn({16, 6}));
  const auto eye = torch::eye(3).expand({16, 3, 3});
  EXPECT_LT((torch::bmm(r, r.transpose(1, 2)) - eye).abs().max().item<float>(), 1e-5);
  EXPECT_LT((torch::det(r) - 1).abs().max().item<float>(), 1e-5);
}

TEST(Hops, OrientationRepresentationMatchesGeometryAndIgnoresTheSymmetry) {
  const Eigen::Matrix3d w = geometry::rotation_from_euler(Eigen::Vector3d(0.3, -0.5, 1.1));
  for (const auto& [axial, axis] : {std::pair{true, 2}, std::pair{false, 2}, std::pair{false, 1}}) {
    const geometry::Symmetry sym{
        axial ? geometry::Symmetry::Kind::kAxial : geometry::Symmetry::Kind::kReflection, axis};
    const Eigen::VectorXd ref = geometry::orientation_representation(w, sym);
    const auto t = orientation_representation(to_tensor(w), axial, axis);
    ASSERT_EQ(t.size(1), ref.size());
    for (int k = 0; k < ref.size(); ++k) EXPECT_NEAR(t[0][k].item<double>(), ref[k], 1e-12);
  }
  // The loss between a bottle and the same bottle spun about its axis is zero; a tilt is not.
  const auto spun = to_tensor(w * geometry::axis_rotation(2, 1.3));
  const auto tilted = to_tensor(w * geometry::axis_rotation(0, 0.3));
  const auto base = orientation_representation(to_tensor(w), true, 2);
  EXPECT_NEAR(torch::mse_loss(orientation_representation(spun, true, 2), base).item<double>(), 0.0,
              1e-20);
  EXPECT_GT(torch::mse_loss(orientation_representation(tilted, true, 2), base).item<double>(),
            1e-3);
}

TEST(Hops, ShapesOfEveryOutputAndTheAblations) {
  torch::manual_seed(1);
  for (const auto& [uses_hand, refine, joints] :
       {std::tuple{true, true, false}, std::tuple{false, false, false},
        std::tuple{true, true, true}}) {
    HopsOptions opt;
    opt.object_uses_hand = uses_hand;
    opt.hand_refinement = refine;
    opt.hand_as_joints = joints;
    HopsNet net(opt);
    HopsInput in{torch::randn({2, 3, 128, 128}),
                 torch::randn({2, 3, 64, 64}),
                 torch::randn({2, 3, 128, 128}),
                 torch::randn({2, 3, 64, 64}),
                 {},
                 {},
                 torch::randn({2, 63}),
                 {},
                 torch::randn({2, 6})};
    const HopsOutput out = net->forward(in);
    EXPECT_EQ(out.p_hand.sizes(), (std::vector<int64_t>{2, 3}));
    EXPECT_EQ(out.w_hand.sizes(), (std::vector<int64_t>{2, 3, 3}));
    EXPECT_EQ(out.beta.sizes(), (std::vector<int64_t>{2, 21}));
    EXPECT_EQ(out.p_object.sizes(), (std::vector<int64_t>{2, 3}));
    EXPECT_EQ(out.w_object.sizes(), (std::vector<int64_t>{2, 3, 3}));
    EXPECT_EQ(out.shape.sizes(), (std::vector<int64_t>{2, 128}));
    EXPECT_EQ(out.beta_refined.sizes(), (std::vector<int64_t>{2, 21}));
    EXPECT_EQ(out.p_hand_refined.equal(out.p_hand), !refine);
    const auto dm = net->encode_voxels(torch::rand({3, 1, 50, 50, 50}).gt(0.5).to(torch::kFloat32));
    EXPECT_EQ(dm.sizes(), (std::vector<int64_t>{3, 128}));
    EXPECT_EQ(net->match_logits(out.shape, dm).sizes(), (std::vector<int64_t>{2, 3}));
  }
}

// A network whose o_p ends in zeros (eval mode), and two random images given a hand at p_hand
// (keypoints scattered by `spread` m around it), for the position parameterisation tests.
HopsNet zero_offset_net(const HopsOptions& opt) {
  HopsNet net(opt);
  net->eval();
  torch::NoGradGuard no_grad;
  for (auto& p : net->named_parameters())
    if (p.key().rfind("o_p.2.", 0) == 0) p.value().zero_();
  return net;
}
HopsInput given_hand(const torch::Tensor& p_hand, double spread) {
  return {torch::randn({2, 3, 128, 128}),
          torch::randn({2, 3, 64, 64}),
          torch::randn({2, 3, 128, 128}),
          torch::randn({2, 3, 64, 64}),
          p_hand,
          torch::eye(3).expand({2, 3, 3}).contiguous(),
          torch::randn({2, 63}) * spread + p_hand.repeat({1, 21}),
          {},
          torch::randn({2, 6})};
}

// A camera-frame point -> its ray's slopes over tan(fov / 2) and log(z / depth) -> the point.
TEST(Hops, BackProjectionInvertsTheProjection) {
  const double tan_half = std::tan(25 * M_PI / 180);
  const auto p = torch::tensor({{0.05, -0.1, 0.35}, {-0.2, 0.04, 0.8}}, torch::kFloat64);
  const auto z = p.slice(1, 2, 3);
  const auto y = torch::cat(
      {p.slice(1, 0, 1) / z / tan_half, p.slice(1, 1, 2) / z / tan_half, torch::log(z / 0.5)}, 1);
  EXPECT_LT((back_project(y, 0.5, tan_half) - p).abs().max().item<double>(), 1e-12);
  // Per-sample depths: the same slopes, d = 0, land at those depths on the same rays.
  const auto at = back_project(
      torch::cat({y.slice(1, 0, 2), torch::zeros({2, 1}, torch::kFloat64)}, 1), z, tan_half);
  EXPECT_LT((at - p).abs().max().item<double>(), 1e-12);
}

// Image positions anchored to the hand: with o_p's last layer zeroed the object lies on the
// optical axis at the given hand's depth (the wrist joint's for H-JP), and a hand twice as far
// puts it twice as far.
TEST(Hops, ObjectDepthIsAFactorOfTheHands) {
  torch::manual_seed(3);
  for (const bool joints : {false, true}) {
    HopsOptions opt;
    opt.hand_as_joints = joints;
    HopsNet net = zero_offset_net(opt);
    torch::NoGradGuard no_grad;
    const auto p_hand = torch::tensor({{0.05f, -0.02f, 0.45f}, {-0.1f, 0.03f, 0.6f}});
    HopsInput in = given_hand(p_hand, 0.02);
    const auto keypoints = in.keypoints;
    const auto depth = (joints ? keypoints : p_hand).slice(1, 2, 3);
    const auto at = net->forward(in).p_object;
    EXPECT_LT(at.slice(1, 0, 2).abs().max().item<float>(), 1e-6);
    EXPECT_LT((at.slice(1, 2, 3) - depth).abs().max().item<float>(), 1e-6);
    in.p_hand = p_hand * 2;
    in.keypoints = keypoints * 2;
    EXPECT_LT((net->forward(in).p_object.slice(1, 2, 3) - 2 * depth).abs().max().item<float>(),
              1e-5);
  }
}

// With crop boxes, the position heads read them and nothing else does: other boxes move the
// hand and the object, not their orientations, joints or shape; a model without them ignores
// them, and one with them refuses to run without.
TEST(Hops, PositionHeadsReadTheCropBoxes) {
  torch::manual_seed(4);
  HopsNet net{HopsOptions{}};
  net->eval();
  torch::NoGradGuard no_grad;
  HopsInput in = given_hand(torch::tensor({{0.05f, -0.02f, 0.45f}, {-0.1f, 0.03f, 0.6f}}), 0.02);
  in.p_hand = in.w_hand = torch::Tensor();  // the network's own hand, as at inference
  const HopsOutput a = net->forward(in);
  in.crop_boxes = in.crop_boxes + 0.5;
  const HopsOutput b = net->forward(in);
  for (const auto& [x, y] : {std::pair{a.p_hand, b.p_hand}, std::pair{a.p_object, b.p_object},
                             std::pair{a.p_hand_refined, b.p_hand_refined}})
    EXPECT_GT((x - y).abs().max().item<float>(), 1e-4);
  for (const auto& [x, y] : {std::pair{a.w_hand, b.w_hand}, std::pair{a.beta, b.beta},
                             std::pair{a.w_object, b.w_object}, std::pair{a.shape, b.shape}})
    EXPECT_TRUE(x.equal(y));
  in.crop_boxes = torch::Tensor();
  EXPECT_THROW(net->forward(in), std::invalid_argument);
  HopsOptions without;
  without.crop_boxes = false;
  HopsNet plain(without);
  plain->eval();
  EXPECT_EQ(plain->forward(in).p_object.sizes(), (std::vector<int64_t>{2, 3}));
}

// An output that reads a changed input moves; one that does not stays exactly the same.
void expect_moved_iff(bool reads, const torch::Tensor& after, const torch::Tensor& before) {
  const float moved = (after - before).abs().max().item<float>();
  if (reads) {
    EXPECT_GT(moved, 1e-5);
  } else {
    EXPECT_EQ(moved, 0.0f);
  }
}

// A network of `options` in evaluation mode on two given hands, then on them after `change`.
std::pair<HopsOutput, HopsOutput> outputs_before_and_after(
    const HopsOptions& options, const std::function<void(HopsInput&)>& change) {
  HopsNet net(options);
  net->eval();
  torch::NoGradGuard no_grad;
  HopsInput in = given_hand(torch::tensor({{0.05f, -0.02f, 0.45f}, {-0.1f, 0.03f, 0.6f}}), 0.02);
  const HopsOutput before = net->forward(in);
  change(in);
  return {before, net->forward(in)};
}

// With position_hand_rotation, o_p reads the given hand's orientation; without, it does not.
TEST(Hops, ObjectPositionReadsTheHandsRotationWhenAsked) {
  torch::manual_seed(6);
  for (const bool rotation : {true, false}) {
    HopsOptions opt;
    opt.position_hand_rotation = rotation;
    const auto [before, after] = outputs_before_and_after(opt, [](HopsInput& in) {
      in.w_hand = rotation_from_6d(torch::randn({2, 6}));
    });
    expect_moved_iff(rotation, after.p_object, before.p_object);
  }
}

// With hand_position_crop, h_p and h'_p read X_H^c; without, they do not. The hand is given, so
// the object (h'_p's other input) does not move with the crop.
TEST(Hops, HandPositionReadsTheHandCropWhenAsked) {
  torch::manual_seed(7);
  for (const bool crop : {true, false}) {
    HopsOptions opt;
    opt.hand_position_crop = crop;
    const auto [before, after] = outputs_before_and_after(
        opt, [](HopsInput& in) { in.hand_crop = torch::randn_like(in.hand_crop); });
    EXPECT_TRUE(after.p_object.equal(before.p_object));
    expect_moved_iff(crop, after.p_hand, before.p_hand);
    expect_moved_iff(crop, after.p_hand_refined, before.p_hand_refined);
    EXPECT_FALSE(after.w_hand.equal(before.w_hand));  // W_H reads the crop either way
  }
}

// Metric positions, anchored: o_p's output is an offset (decimetres) from the hand's position,
// so with o_p's last layer zeroed the object sits exactly at the given hand (H-PC) or wrist
// joint (H-JP), and moving the hand moves the object by as much. Unanchored, it stays put.
TEST(Hops, MetricObjectPositionIsAnOffsetFromTheHand) {
  torch::manual_seed(3);
  for (const auto& [relative, joints] :
       {std::pair{true, false}, std::pair{true, true}, std::pair{false, false}}) {
    HopsOptions opt;
    opt.image_positions = false;
    opt.object_position_relative = relative;
    opt.hand_as_joints = joints;
    HopsNet net = zero_offset_net(opt);
    torch::NoGradGuard no_grad;
    const auto p_hand = torch::tensor({{0.05f, -0.02f, 0.45f}, {-0.1f, 0.03f, 0.6f}});
    HopsInput in = given_hand(p_hand, 0.05);
    const auto keypoints = in.keypoints;
    const auto anchor = joints ? keypoints.slice(1, 0, 3) : p_hand;
    const auto at = net->forward(in).p_object;
    if (relative) {
      EXPECT_LT((at - anchor).abs().max().item<float>(), 1e-6);
    } else {
      EXPECT_LT(at.abs().max().item<float>(), 1e-6);  // zero output: the camera origin
    }
    // A 3 cm shift of the hand input.
    const auto shift = torch::tensor({0.03f, 0.f, 0.f}).repeat({2, 1});
    in.p_hand = p_hand + shift;
    in.keypoints = keypoints + shift.repeat({1, 21});
    const auto moved = net->forward(in).p_object - at;
    EXPECT_NEAR(moved[0][0].item<float>(), relative ? 0.03f : 0.f, 1e-6);
  }
}

// A few Adam steps on a fixed batch reduce the losses of every head.
TEST(Hops, LossesFallOverAFewSteps) {
  torch::manual_seed(2);
  torch::set_num_threads(2);
  HopsOptions opt;
  opt.image_size = 32;
  opt.crop_size = 16;
  opt.voxel_size = 16;
  opt.embedding = 16;
  HopsNet net(opt);
  const int n = 8;
  HopsInput in{torch::randn({n, 3, 32, 32}),
               torch::randn({n, 3, 16, 16}),
               torch::randn({n, 3, 32, 32}),
               torch::randn({n, 3, 16, 16}),
               {},
               {},
               {},
               {},
               torch::randn({n, 6})};
  // Positions in front of the camera, as images show them (depth 0.3 to 0.7 m).
  const auto ahead = torch::tensor({0.f, 0.f, 0.5f});
  const auto p_h = torch::randn({n, 3}) * 0.1 + ahead, beta = torch::rand({n, 21}),
             p_o = torch::randn({n, 3}) * 0.1 + ahead;
  const auto w_o = rotation_from_6d(torch::randn({n, 6}));
  const auto voxels = torch::rand({n, 1, 16, 16, 16}).gt(0.5).to(torch::kFloat32);
  auto loss_of = [&] {
    const HopsOutput out = net->forward(in);
    const auto match = torch::binary_cross_entropy_with_logits(
        net->match_logits(out.shape, net->encode_voxels(voxels)), torch::eye(n));
    return torch::mse_loss(out.p_hand, p_h) + torch::mse_loss(out.beta, beta) +
           torch::mse_loss(out.p_object, p_o) +
           torch::mse_loss(orientation_representation(out.w_object, false, 2),
                           orientation_representation(w_o, false, 2)) +
           torch::mse_loss(out.p_hand_refined, p_h) + match;
  };
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  const double first = loss_of().item<double>();
  for (int step = 0; step < 30; ++step) {
    adam.zero_grad();
    auto l = loss_of();
    l.backward();
    adam.step();
  }
  EXPECT_LT(loss_of().item<double>(), 0.5 * first);
}

dataset::Batch random_batch(int n, int s, int c) {
  dataset::Batch b;
  b.size = n, b.image_size = s, b.crop_size = c;
  auto fill = [](std::vector<float>& v, std::size_t count, float lo, float hi, unsigned seed) {
    v.resize(count);
    for (std::size_t i = 0; i < count; ++i)
      v[i] = lo + (hi - lo) * static_cast<float>((i * 2654435761u + seed) % 1000) / 1000.0f;
  };
  fill(b.x, n * 3 * s * s, -1, 1, 1);
  fill(b.hand_crop, n * 3 * c * c, -1, 1, 2);
  fill(b.object_only, n * 3 * s * s, -1, 1, 3);
  fill(b.object_crop, n * 3 * c * c, -1, 1, 4);
  fill(b.crop_boxes, n * 6, -1, 0, 9);
  fill(b.p_hand, n * 3, -0.1f, 0.5f, 5);
  fill(b.beta, n * 21, 0, 1, 6);
  fill(b.keypoints, n * 63, -0.1f, 0.5f, 7);
  fill(b.p_object, n * 3, -0.1f, 0.5f, 8);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d r =
        geometry::rotation_from_euler(Eigen::Vector3d(0.1 * i, 0.2, -0.3 * i));
    for (int k = 0; k < 9; ++k) b.w_hand.push_back(static_cast<float>(r(k / 3, k % 3)));
    for (int k = 0; k < 9; ++k) b.w_object.push_back(static_cast<float>(r(k % 3, k / 3)));
    b.category.push_back(i % 2 ? "bottle" : "knife");
  }
  return b;
}

geometry::Symmetry symmetry_of(const std::string& c) {
  if (c == "bottle") return {geometry::Symmetry::Kind::kAxial, 2};
  if (c == "knife") return {geometry::Symmetry::Kind::kReflection, 2};
  throw core::InputError("test", c, "bottle or knife");
}

TEST(HopsTrain, BatchLossesFallAndCheckpointsRoundTrip) {
  torch::manual_seed(3);
  HopsOptions opt;
  opt.image_size = 32, opt.crop_size = 16, opt.voxel_size = 16, opt.embedding = 16;
  HopsNet net(opt);
  const dataset::Batch batch = random_batch(6, 32, 16);
  const HopsInput in = to_input(batch);
  const HopsTargets target = to_targets(batch);
  EXPECT_EQ(in.x.sizes(), (std::vector<int64_t>{6, 3, 32, 32}));
  dataset::Batch short_boxes = batch;
  short_boxes.crop_boxes.pop_back();
  EXPECT_THROW(to_input(short_boxes), core::InputError);
  EXPECT_EQ(target.w_object.sizes(), (std::vector<int64_t>{6, 3, 3}));
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  const double first = hops_losses(net->forward(in), target, symmetry_of).total.item<double>();
  for (int step = 0; step < 25; ++step) {
    adam.zero_grad();
    hops_losses(net->forward(in), target, symmetry_of).total.backward();
    adam.step();
  }
  EXPECT_LT(hops_losses(net->forward(in), target, symmetry_of).total.item<double>(), 0.5 * first);

  // Save, load into a fresh network: same outputs in evaluation mode.
  tograsp::testing::TempDir tmp;
  const auto file = tmp / "hops.pt";
  save_checkpoint(file, net, {"bottle", "knife"}, 7);
  HopsNet other(opt);
  EXPECT_EQ(load_checkpoint(file, other, {"bottle", "knife"}), 7);
  net->eval();
  other->eval();
  EXPECT_TRUE(torch::allclose(net->forward(in).p_object, other->forward(in).p_object));
  // Another category list or another network shape is refused.
  EXPECT_THROW(load_checkpoint(file, other, {"bottle", "knife", "spoon"}), core::InputError);
  HopsOptions wider = opt;
  wider.embedding = 32;
  HopsNet mismatched(wider);
  EXPECT_THROW(load_checkpoint(file, mismatched, {"bottle", "knife"}), core::InputError);
  // An option this build does not know (a newer tograsp's model) is named, not loaded.
  std::string meta = core::read_file(std::filesystem::path(file.string() + ".json"));
  meta.insert(meta.find("\"options\": {") + 12, "\"from_a_newer_build\": true, ");
  core::write_file_atomic(std::filesystem::path(file.string() + ".json"), meta);
  try {
    checkpoint_options(file);
    ADD_FAILURE() << "an unknown option was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("options/from_a_newer_build"), std::string::npos)
        << e.what();
  }
  core::write_file_atomic(tmp / "junk.pt.json", "{\"format\": 1, \"network\": \"hops\"}");
  EXPECT_THROW(load_checkpoint(tmp / "junk.pt", other, {"bottle", "knife"}), core::InputError);
  EXPECT_THROW(hops_losses(
                   net->forward(in),
                   [&] {
                     auto t = target;
                     t.category[0] = "cup";
                     return t;
                   }(),
                   symmetry_of),
               core::InputError);
}

// A run started from a model without crop boxes and W_H in o_p starts as that model: every
// tensor copied, the new columns zero, so that any boxes and hand give the old outputs. Dropping
// the hand input keeps the image columns of the object heads.
TEST(HopsTrain, InitFromAModelWithFewerInputsStartsAsThatModel) {
  torch::manual_seed(5);
  HopsOptions old_opt;
  old_opt.image_size = 32, old_opt.crop_size = 16, old_opt.voxel_size = 16, old_opt.embedding = 16;
  old_opt.crop_boxes = old_opt.position_hand_rotation = old_opt.hand_position_crop = false;
  HopsNet old_net(old_opt);
  tograsp::testing::TempDir tmp;
  const auto file = tmp / "old.pt";
  const std::vector<std::string> cats = {"bottle", "knife"};
  save_checkpoint(file, old_net, cats, 3);
  HopsOptions new_opt = old_opt;
  new_opt.crop_boxes = new_opt.position_hand_rotation = new_opt.hand_position_crop = true;
  HopsNet boxed(new_opt);
  const auto [copied, kept] = init_from_checkpoint({file}, boxed, cats);
  EXPECT_EQ(kept, 0);
  EXPECT_EQ(copied, static_cast<int>(boxed->parameters().size() + boxed->buffers().size()));
  old_net->eval();
  boxed->eval();
  torch::NoGradGuard no_grad;
  HopsInput in = to_input(random_batch(3, 32, 16));
  const HopsOutput a = old_net->forward(in), b = boxed->forward(in);
  for (const auto& [x, y] :
       {std::pair{a.p_hand, b.p_hand}, std::pair{a.p_object, b.p_object},
        std::pair{a.p_hand_refined, b.p_hand_refined}, std::pair{a.w_object, b.w_object}})
    EXPECT_LT((x - y).abs().max().item<float>(), 1e-6);
  HopsOptions no_hand = old_opt;
  no_hand.object_uses_hand = false;
  HopsNet ablated(no_hand);
  EXPECT_EQ(init_from_checkpoint({file}, ablated, cats).second, 0);
  const auto w = ablated->named_parameters()["o_w.0.weight"];
  const auto w_old = old_net->named_parameters()["o_w.0.weight"];
  EXPECT_EQ(w.size(1) + 9, w_old.size(1));  // W_H's nine numbers dropped
  EXPECT_TRUE(w.equal(w_old.slice(1, 0, w.size(1))));
  EXPECT_THROW(init_from_checkpoint({tmp / "missing.pt"}, boxed, cats), core::InputError);
}

// Several models: every floating-point tensor is their mean; models of other networks are
// refused by name.
TEST(HopsTrain, InitFromSeveralModelsAveragesTheirWeights) {
  HopsOptions opt;
  opt.image_size = 32, opt.crop_size = 16, opt.voxel_size = 16, opt.embedding = 16;
  tograsp::testing::TempDir tmp;
  const std::vector<std::string> cats = {"bottle", "knife"};
  std::vector<HopsNet> nets;
  for (int k = 0; k < 3; ++k) {
    torch::manual_seed(10 + k);
    nets.emplace_back(opt);
    save_checkpoint(tmp / ("m" + std::to_string(k) + ".pt"), nets.back(), cats, k);
  }
  HopsNet mean(opt);
  const auto [copied, kept] =
      init_from_checkpoint({tmp / "m0.pt", tmp / "m1.pt", tmp / "m2.pt"}, mean, cats);
  EXPECT_EQ(kept, 0);
  EXPECT_EQ(copied, static_cast<int>(mean->parameters().size() + mean->buffers().size()));
  for (const auto& name : {"o_w.0.weight", "h_p.0.bias"}) {
    const auto want = (nets[0]->named_parameters()[name] + nets[1]->named_parameters()[name] +
                       nets[2]->named_parameters()[name]) /
                      3;
    EXPECT_FALSE(nets[0]->named_parameters()[name].equal(nets[1]->named_parameters()[name]));
    EXPECT_LT((mean->named_parameters()[name] - want).abs().max().item<float>(), 1e-6) << name;
  }
  HopsOptions other = opt;
  other.crop_boxes = false;
  HopsNet different(other);
  save_checkpoint(tmp / "other.pt", different, cats, 0);
  try {
    init_from_checkpoint({tmp / "m0.pt", tmp / "other.pt"}, mean, cats);
    ADD_FAILURE() << "models of two networks averaged";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other.pt.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(init_from_checkpoint({}, mean, cats), core::InputError);
}

// Hand-only samples (FHB, category "") count for the initial hand and nothing else.
TEST(HopsTrain, HandOnlySamplesTrainTheHandOnly) {
  torch::manual_seed(6);
  HopsOptions opt;
  opt.image_size = 32, opt.crop_size = 16, opt.voxel_size = 16, opt.embedding = 16;
  HopsNet net(opt);
  net->eval();
  dataset::Batch batch = random_batch(4, 32, 16);
  batch.category[0] = batch.category[2] = "";
  const HopsOutput out = net->forward(to_input(batch));
  const HopsTargets t = to_targets(batch);
  const HopsLosses mixed = hops_losses(out, t, symmetry_of);
  // The same outputs and targets restricted to samples 1 and 3.
  const auto idx = torch::tensor(std::vector<int64_t>{1, 3}, torch::kLong);
  auto pick = [&](const torch::Tensor& x) { return x.index_select(0, idx); };
  HopsOutput o2 = out;
  for (torch::Tensor* x : {&o2.p_hand, &o2.w_hand, &o2.beta, &o2.p_object, &o2.w_object,
                           &o2.p_hand_refined, &o2.w_hand_refined, &o2.beta_refined})
    *x = pick(*x);
  HopsTargets t2 = t;
  for (torch::Tensor* x : {&t2.p_hand, &t2.w_hand, &t2.beta, &t2.p_object, &t2.w_object})
    *x = pick(*x);
  t2.category = {t.category[1], t.category[3]};
  const HopsLosses subset = hops_losses(o2, t2, symmetry_of);
  EXPECT_NEAR(mixed.object.item<double>(), subset.object.item<double>(), 1e-6);
  EXPECT_NEAR(mixed.refined.item<double>(), subset.refined.item<double>(), 1e-6);
  EXPECT_GT(std::abs(mixed.hand.item<double>() - subset.hand.item<double>()), 1e-6);  // all four
  // The position weight scales the position terms only.
  const HopsLosses heavy = hops_losses(out, t, symmetry_of, 10.0);
  const double p_hand = torch::mse_loss(out.p_hand, t.p_hand).item<double>();
  EXPECT_NEAR(heavy.hand.item<double>() - mixed.hand.item<double>(), 9 * p_hand, 1e-5);
  batch.category = {"", "", "", ""};
  const HopsLosses none = hops_losses(out, to_targets(batch), symmetry_of);
  EXPECT_EQ(none.object.item<double>(), 0.0);
  EXPECT_NEAR(none.total.item<double>(), none.hand.item<double>(), 1e-9);
}

// H-JP inputs: joint positions from the forward kinematics, and the training noise on W_H
// carried over to them exactly.
TEST(HopsTrain, HandKeypointsFollowTheKinematicsAndTheNoise) {
  const hand::HandModel model;
  const hand::Beta beta = hand::HandModel::clamp(hand::Beta::Constant(0.3));
  const geometry::Pose T =
      geometry::make_pose(geometry::rotation_from_euler(Eigen::Vector3d(0.4, -0.2, 1.0)),
                          Eigen::Vector3d(0.05, -0.02, 0.4));
  const Eigen::Matrix3d noise = geometry::rotation_from_euler(Eigen::Vector3d(0.3, 0.1, -0.4));
  auto tensor = [](const Eigen::MatrixXd& m) {
    auto t = torch::empty({1, m.rows(), m.cols()}, torch::kFloat32);
    for (int r = 0; r < m.rows(); ++r)
      for (int c = 0; c < m.cols(); ++c) t[0][r][c] = static_cast<float>(m(r, c));
    return t;
  };
  const auto p = tensor(T.translation().transpose()).reshape({1, 3});
  const auto w = tensor(T.linear()), b = tensor(beta.transpose()).reshape({1, 21});
  const auto k = hand_keypoints(model, p, w, b);
  const hand::Keypoints truth = hand::posed_keypoints(model, T, beta);
  ASSERT_EQ(k.sizes(), (std::vector<int64_t>{1, 63}));
  for (int j = 0; j < hand::kKeypoints; ++j)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(k[0][3 * j + a].item<double>(), truth[j][a], 1e-6);
  const auto noisy = tensor(noise * T.linear());
  const auto moved = rotate_keypoints(k, p, w, noisy);
  const hand::Keypoints expected =
      hand::posed_keypoints(model, geometry::make_pose(noise * T.linear(), T.translation()), beta);
  for (int j = 0; j < hand::kKeypoints; ++j)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(moved[0][3 * j + a].item<double>(), expected[j][a], 1e-5);
}

// The predictor runs the paper's chain, retrieves a mesh of the asked category, and for H-JP
// feeds the object predictor the joints of the network's own hand.
TEST(HopsPredict, RetrievesFromTheCategoryAndMatchesTheForwardPass) {
  tograsp::testing::TempDir tmp;
  const auto reg = objects::CategoryRegistry::builtin();
  const objects::Library lib = objects::Library::create(tmp / "lib");
  for (const std::string c : {"bottle", "knife", "spoon"}) {
    for (int i = 0; i < 2; ++i) {
      core::Rng rng = core::Rng(5).derive(c + std::to_string(i));
      lib.add(reg.get(c), c + "_000" + std::to_string(i), "train",
              objects::generate_object(reg.get(c), rng).mesh, {});
    }
  }
  for (const bool joints : {false, true}) {
    torch::manual_seed(4);
    HopsOptions opt;
    opt.image_size = 32, opt.crop_size = 16, opt.embedding = 16, opt.hand_as_joints = joints;
    HopsNet net(opt);
    const auto model = tmp / (joints ? "hjp" : "hpc");
    save_checkpoint(model / "last.pt", net, reg.names(), 0);
    const HopsPredictor predictor(model, tmp / "lib");
    const dataset::Batch batch = random_batch(3, 32, 16);
    const std::vector<std::string> cats = {"spoon", "bottle", "knife"};
    const auto out = predictor.predict(batch, cats);
    ASSERT_EQ(out.size(), 3u);
    net->eval();
    torch::NoGradGuard no_grad;
    HopsInput in = to_input(batch);
    const hand::HandModel& hm = predictor.hand();
    in.keypoints_of = [&](const torch::Tensor& p, const torch::Tensor& w, const torch::Tensor& b) {
      return hand_keypoints(hm, p, w, b);
    };
    const HopsOutput direct = net->forward(in);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(out[i].category, cats[i]);
      EXPECT_EQ(out[i].mesh_id.rfind(cats[i] + "_", 0), 0u) << out[i].mesh_id;
      EXPECT_GT(out[i].probability, 0.0);
      EXPECT_LT(out[i].probability, 1.0);
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(out[i].T_camera_object.translation()[a], direct.p_object[i][a].item<double>(),
                    1e-5);
        EXPECT_NEAR(out[i].T_camera_hand_refined.translation()[a],
                    direct.p_hand_refined[i][a].item<double>(), 1e-5);
      }
      EXPECT_NEAR((out[i].T_camera_object.linear().transpose() * out[i].T_camera_object.linear() -
                   Eigen::Matrix3d::Identity())
                      .norm(),
                  0.0, 1e-5);
    }
    // The diagnostic with the true hand equals the forward pass given the labelled hand.
    const auto given = predictor.predict(batch, cats, /*true_hand=*/true);
    HopsInput with_truth = to_input(batch);
    const HopsTargets truth = to_targets(batch);
    with_truth.p_hand = truth.p_hand, with_truth.w_hand = truth.w_hand;
    with_truth.keypoints = truth.keypoints;
    const HopsOutput told = net->forward(with_truth);
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(given[i].T_camera_object.translation()[a], told.p_object[i][a].item<double>(),
                    1e-5);
    EXPECT_THROW(predictor.predict(batch, {"spoon", "bottle", "cup"}), core::InputError);
    EXPECT_THROW(predictor.predict(random_batch(1, 48, 16), {"knife"}), core::InputError);
    EXPECT_THROW(predictor.voxels("knife", "knife_0099"), core::InputError);
  }
  EXPECT_THROW(HopsPredictor(tmp / "nowhere", tmp / "lib"), core::InputError);
  EXPECT_THROW(HopsPredictor(tmp / "hpc", tmp / "lib", -1.0), core::InputError);
}

// The expected-F1 choice falls back on the typical shape when the match is unsure, keeps a
// clear match, and is the plain argmax at T = 0.
TEST(HopsPredict, ExpectedF1ChoiceFallsBackOnTheTypicalShape) {
  auto box = [](int x0, int x1) {
    geometry::GridFrame frame;
    frame.n = 8;
    geometry::VoxelGrid g(frame);
    g.occupancy.assign(8 * 8 * 8, 0);
    for (int x = x0; x < x1; ++x)
      for (int y = 2; y < 6; ++y)
        for (int z = 2; z < 6; ++z) g.occupancy[g.index(x, y, z)] = 1;
    return g;
  };
  // Two long boxes alike, a short one unlike them.
  const std::vector<geometry::VoxelGrid> grids = {box(0, 7), box(1, 8), box(3, 5)};
  const auto f1 = geometry::pairwise_f1(grids);
  const std::vector<double> unsure = {0.0, 0.0, 0.3};  // the short box barely first
  EXPECT_EQ(expected_f1_choice(unsure, f1, 0.0), 2u);
  EXPECT_LT(expected_f1_choice(unsure, f1, 1.0), 2u);
  EXPECT_EQ(expected_f1_choice({0.0, 0.0, 8.0}, f1, 1.0), 2u);  // a clear match stays
  EXPECT_THROW(expected_f1_choice({}, f1, 1.0), core::InputError);
  EXPECT_THROW(expected_f1_choice(unsure, {1.0}, 1.0), core::InputError);
}

// Re-expressing a prediction for a longer focal length keeps every position on its pixel ray
// and scales its depth by the focal ratio.
TEST(HopsPredict, ForCameraKeepsThePixelAndScalesTheDepth) {
  const render::Camera trained = render::Camera::with_fov(128, 128, 50 * M_PI / 180);
  render::Camera actual = trained;
  actual.fx *= 2, actual.fy *= 2, actual.cx += 10;
  HopsPrediction p;
  p.T_camera_object =
      geometry::make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.05, -0.03, 0.4));
  p.T_camera_hand = p.T_camera_hand_refined = p.T_camera_object;
  const HopsPrediction q = for_camera(p, trained, actual);
  EXPECT_NEAR(q.T_camera_object.translation().z(), 0.8, 1e-12);
  const Eigen::Vector2d before = trained.project(p.T_camera_object.translation()),
                        after = actual.project(q.T_camera_object.translation());
  EXPECT_NEAR((before - after).norm(), 0.0, 1e-9);
  const HopsPrediction same = for_camera(p, trained, trained);
  EXPECT_NEAR((same.T_camera_hand.translation() - p.T_camera_hand.translation()).norm(), 0.0,
              1e-12);
}

TEST(HopsEval, MetricsOnHandMadeCases) {
  hand::Keypoints a;
  for (int k = 0; k < hand::kKeypoints; ++k) a[k] = Eigen::Vector3d(0.01 * k, 0.02, -0.005 * k);
  hand::Keypoints shifted = a;
  for (auto& p : shifted) p += Eigen::Vector3d(0.3, -0.1, 0.2);
  EXPECT_NEAR(hp_error_mm(shifted, a), 0.0, 1e-9);  // root-relative: a global shift costs nothing
  hand::Keypoints one = a;
  one[7] += Eigen::Vector3d(0.021, 0, 0);  // one joint 21 mm off: 1 mm over 21 joints
  EXPECT_NEAR(hp_error_mm(one, a), 1.0, 1e-9);
  hand::Beta b = hand::Beta::Zero(), c = hand::Beta::Zero();
  c[3] = 21 * M_PI / 180;
  EXPECT_NEAR(joint_mae_deg(c, b), 1.0, 1e-9);
  EXPECT_NEAR(position_mae_mm(Eigen::Vector3d(0.003, -0.006, 0), Eigen::Vector3d::Zero()), 3.0,
              1e-9);
}

}  // namespace
}  // namespace tograsp::nets
