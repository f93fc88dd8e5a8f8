#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/nets/hops.hpp"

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
                 torch::randn({2, 63})};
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
               {}};
  const auto p_h = torch::randn({n, 3}), beta = torch::rand({n, 21}), p_o = torch::randn({n, 3});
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

}  // namespace
}  // namespace tograsp::nets
