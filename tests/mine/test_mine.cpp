#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <fstream>
#include <opencv2/imgproc.hpp>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/mine/distribution.hpp"
#include "tograsp/mine/evaluate.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/mine/preprocess.hpp"
#include "tograsp/mine/settle.hpp"
#include "tograsp/objects/generators.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/render/colour_map.hpp"

namespace tograsp::mine {
namespace {

using Eigen::Vector3d;
using geometry::Pose;
namespace fs = std::filesystem;
using testing::near_matrix;

Pose random_pose(core::Rng& rng) {
  const Vector3d e(rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3));
  return geometry::make_pose(
      geometry::rotation_from_euler(e),
      Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(0.3, 0.8)));
}

const hand::HandModel& hand_model() {
  static const hand::HandModel h(grasp::builtin_hand_config().hand_length);
  return h;
}

TEST(Mine, ObjectFrameRoundTrip) {
  core::Rng rng(7);
  for (int i = 0; i < 20; ++i) {
    const Pose T_co = random_pose(rng), T_oh = random_pose(rng);
    const Pose T_ch = T_co * T_oh;
    EXPECT_TRUE(near_matrix(object_frame(T_co, T_ch).matrix(), T_oh.matrix(), 1e-12));
    EXPECT_TRUE(near_matrix((T_co * object_frame(T_co, T_ch)).matrix(), T_ch.matrix(), 1e-12));
  }
}

// A hand placed by a known g on a box, seen by a camera: the camera-frame poses give back g.
TEST(Mine, GraspFromKnownHandPoseOnKnownMesh) {
  const auto box = testing::box_mesh(0.10, 0.06, 0.05);
  grasp::SurfaceGrasp g;
  g.point = Vector3d(0.01, -0.02, 0.025);  // on the top face, normal +z
  g.normal = Vector3d::UnitZ();
  g.roll = 0.7;
  g.offset = 0.012;
  core::Rng rng(3);
  const Pose T_co = random_pose(rng);
  const Pose T_ch = T_co * grasp::hand_pose(hand_model(), g);
  const auto back = grasp::surface_grasp(hand_model(), box, object_frame(T_co, T_ch));
  EXPECT_TRUE(near_matrix(back.point, g.point, 1e-9));
  EXPECT_TRUE(near_matrix(back.normal, g.normal, 1e-12));
  EXPECT_NEAR(back.roll, g.roll, 1e-9);
  EXPECT_NEAR(back.offset, g.offset, 1e-9);
}

// A hand resting on a box, seen 12 % too far: settling its depth on its contacts brings it
// back along its ray.
TEST(Mine, SettleDepthFindsTheTouchingDepth) {
  const auto box = testing::box_mesh(0.16, 0.12, 0.05);
  grasp::SurfaceGrasp g;
  g.point = Vector3d(0, 0, 0.025);
  g.normal = Vector3d::UnitZ();
  g.offset = 0.0;
  core::Rng rng(5);
  const Pose T_co = random_pose(rng);
  const Pose T_ch = T_co * grasp::hand_pose(hand_model(), g);
  const geometry::DistanceField field(box, 0.003, 0.03);
  Pose far = T_ch;
  far.translation() *= 1.12;
  double scale = 0;
  const Pose settled =
      settle_depth(hand_model(), hand::Beta::Zero(), far, T_co, field, 0.3, &scale);
  EXPECT_NEAR(scale, 1 / 1.12, 0.011);
  EXPECT_LT((settled.translation() - T_ch.translation()).norm(), 0.008);
  EXPECT_TRUE(near_matrix(settled.linear(), T_ch.linear(), 1e-12));
  // Already touching: kept (within the 1 % grid).
  settle_depth(hand_model(), hand::Beta::Zero(), T_ch, T_co, field, 0.3, &scale);
  EXPECT_NEAR(scale, 1.0, 0.011);
}

// A box on the +x, +z side of its frame (a handle with nothing at the other end), a hand resting
// on it, and the object predicted turned end for end: the turn that gives the hand its contact back
// is taken, and a right prediction is kept.
TEST(Mine, SettleEndsTurnsTheObjectBackUnderTheHand) {
  auto box = testing::box_mesh(0.10, 0.08, 0.03);
  geometry::transform(box, Eigen::Affine3d(Eigen::Translation3d(0.07, 0, 0.015)));
  grasp::SurfaceGrasp g;
  g.point = Vector3d(0.07, 0, 0.03);
  g.normal = Vector3d::UnitZ();
  core::Rng rng(11);
  const Pose T_co = random_pose(rng);
  const Pose T_ch = T_co * grasp::hand_pose(hand_model(), g);
  const geometry::DistanceField field(box, 0.003, 0.03);
  const geometry::Symmetry knife{geometry::Symmetry::Kind::kReflection, 2};
  Pose turned = T_co;
  turned.linear() = T_co.linear() * geometry::axis_rotation(2, M_PI);
  const Settled back = settle_ends(hand_model(), hand::Beta::Zero(), T_ch, turned, field,
                                   geometry::end_turns(knife), 0.3);
  EXPECT_EQ(back.turn, 2);
  ASSERT_EQ(back.costs.size(), 3u);
  EXPECT_LT(back.costs[2], back.costs[0] - 0.01);
  EXPECT_TRUE(near_matrix(back.T_camera_object.matrix(), T_co.matrix(), 1e-9));
  const Settled kept = settle_ends(hand_model(), hand::Beta::Zero(), T_ch, T_co, field,
                                   geometry::end_turns(knife), 0.3);
  EXPECT_EQ(kept.turn, 0);
  EXPECT_TRUE(near_matrix(kept.T_camera_object.matrix(), T_co.matrix(), 1e-12));
  // The hand settles as it would on the true pose.
  EXPECT_NEAR(back.scale, kept.scale, 1e-12);
  EXPECT_NEAR(back.costs[2], kept.costs[0], 1e-9);
}

// A long box seen from above, its +x half marked as the tip in the image: the prediction that
// agrees with the image scores near 1, its end-for-end turns near 0, and a pose that puts the
// box outside the mask has no score.
TEST(Mine, EndAgreementReadsTheEndsFromTheImage) {
  const auto box = testing::box_mesh(0.20, 0.03, 0.02);
  core::Rng rng(3);
  const auto surface = geometry::sample_surface(box, 400, rng).points;
  const auto camera = render::Camera::with_fov(160, 120, 60 * M_PI / 180);
  const Pose T_co = geometry::make_pose(geometry::axis_rotation(2, 0.4), Vector3d(0, 0, 0.4));
  cv::Mat mask(120, 160, CV_8U, cv::Scalar(0)), tip(120, 160, CV_32F, cv::Scalar(0.5f));
  for (const auto& q : surface) {
    const Eigen::Vector2d uv = camera.project(T_co * q);
    const cv::Point px(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
    mask.at<uchar>(px) = 255;
    tip.at<float>(px) = q.x() > 0 ? 0.9f : 0.1f;
  }
  const geometry::Symmetry knife{geometry::Symmetry::Kind::kReflection, 2};
  const auto agree = end_agreement(surface, 0, T_co, geometry::end_turns(knife), camera, mask, tip);
  ASSERT_EQ(agree.size(), 3u);
  EXPECT_NEAR(agree[0], 0.9, 0.02);
  EXPECT_LT(agree[1], 0.2);
  EXPECT_LT(agree[2], 0.2);
  const Pose away = geometry::make_pose(Eigen::Matrix3d::Identity(), Vector3d(1, 0, 0.4));
  EXPECT_TRUE(std::isnan(
      end_agreement(surface, 0, away, {Eigen::Matrix3d::Identity()}, camera, mask, tip)[0]));
  EXPECT_THROW(end_agreement(surface, 0, T_co, {Eigen::Matrix3d::Identity()}, camera, mask,
                             cv::Mat(10, 10, CV_32F)),
               core::InputError);
}

// A tip class counts for its category: the object is both halves, the category's score sums
// them, and the tip map is the tip's share.
TEST(Mine, DetectionKeepsTheTipShareOfTheObject) {
  const std::vector<std::string> classes = {"background", "hand", "knife", "knife/tip"};
  std::vector<cv::Mat> p;
  for (int c = 0; c < 4; ++c)
    p.push_back(cv::Mat(100, 100, CV_32F, cv::Scalar(c == 0 ? 0.7 : 0.1)));
  p[0](cv::Rect(10, 10, 20, 20)) = 0.1;
  p[1](cv::Rect(10, 10, 20, 20)) = 0.7;  // hand
  p[0](cv::Rect(40, 40, 40, 10)) = 0.05;
  p[2](cv::Rect(40, 40, 20, 10)) = 0.75, p[3](cv::Rect(40, 40, 20, 10)) = 0.15;  // handle
  p[2](cv::Rect(60, 40, 20, 10)) = 0.15, p[3](cv::Rect(60, 40, 20, 10)) = 0.75;  // blade
  const auto d = detection_from_probabilities(p, classes, {"knife"}, cv::Size(100, 100));
  ASSERT_TRUE(d.has_object());
  EXPECT_EQ(d.category, "knife");
  EXPECT_EQ(d.object_box, cv::Rect(40, 40, 40, 10));
  EXPECT_NEAR(d.object_score, 0.9, 1e-5);
  ASSERT_EQ(d.tip.size(), cv::Size(100, 100));
  EXPECT_NEAR(d.tip.at<float>(45, 45), 0.15 / 0.9, 1e-5);
  EXPECT_NEAR(d.tip.at<float>(45, 75), 0.75 / 0.9, 1e-5);
  // A model without tip classes gives no tip map.
  const auto old = detection_from_probabilities({p[0], p[1], p[2]}, {"background", "hand", "knife"},
                                                {"knife"}, cv::Size(100, 100));
  EXPECT_TRUE(old.tip.empty());
}

// Planes over the square view of a 200 x 100 image (padded by 50 rows above and below).
TEST(Mine, DetectionFromProbabilitiesMapsRegionsToTheImage) {
  const std::vector<std::string> classes = {"background", "hand", "knife", "cup", "spoon"};
  std::vector<cv::Mat> p;
  for (std::size_t c = 0; c < classes.size(); ++c)
    p.push_back(cv::Mat(200, 200, CV_32F, cv::Scalar(c == 0 ? 0.6 : 0.1)));
  p[0](cv::Rect(20, 60, 40, 30)) = 0.05;
  p[1](cv::Rect(20, 60, 40, 30)) = 0.9;  // hand
  p[0](cv::Rect(100, 70, 50, 20)) = 0.1;
  p[2](cv::Rect(100, 70, 50, 20)) = 0.7;  // knife
  p[0](cv::Rect(150, 100, 30, 10)) = 0.1;
  p[3](cv::Rect(150, 100, 30, 10)) = 0.8;  // not a category: background
  p[0](cv::Rect(10, 120, 1, 1)) = 0.1;
  p[4](cv::Rect(10, 120, 1, 1)) = 0.8;  // one pixel: below the minimum area
  const auto d =
      detection_from_probabilities(p, classes, {"bottle", "knife", "spoon"}, cv::Size(200, 100));
  ASSERT_TRUE(d.has_hand());
  ASSERT_TRUE(d.has_object());
  EXPECT_EQ(d.hand_box, cv::Rect(20, 10, 40, 30));
  EXPECT_EQ(d.object_box, cv::Rect(100, 20, 50, 20));
  EXPECT_EQ(d.category, "knife");
  EXPECT_NEAR(d.hand_score, 0.9, 1e-6);
  EXPECT_NEAR(d.object_score, 0.7, 1e-6);
  EXPECT_EQ(d.hand_mask.size(), cv::Size(200, 100));
  EXPECT_EQ(cv::countNonZero(d.object_mask), 50 * 20);

  p[1](cv::Rect(20, 60, 40, 30)) = 0.0;
  const auto none = detection_from_probabilities(p, classes, {"knife"}, cv::Size(200, 100));
  EXPECT_FALSE(none.has_hand());
  EXPECT_THROW(detection_from_probabilities(p, {"background"}, {"knife"}, cv::Size(200, 100)),
               core::InputError);
}

// A one-layer ONNX model written with the ONNX protobuf classes: a 1x1 convolution of the RGB
// input in [0, 1] whose channels score background (green), hand (red minus blue and green)
// and bottle (blue minus red and green).
void write_colour_model(const fs::path& file) {
  onnx::ModelProto model;
  model.set_ir_version(7);
  model.add_opset_import()->set_version(13);
  auto* graph = model.mutable_graph();
  graph->set_name("colours");
  auto value = [](onnx::ValueInfoProto* v, const std::string& name, int channels) {
    v->set_name(name);
    auto* t = v->mutable_type()->mutable_tensor_type();
    t->set_elem_type(onnx::TensorProto::FLOAT);
    for (const int d : {1, channels, 32, 32}) t->mutable_shape()->add_dim()->set_dim_value(d);
  };
  value(graph->add_input(), "image", 3);
  value(graph->add_output(), "scores", 3);
  auto* w = graph->add_initializer();
  w->set_name("weights");
  w->set_data_type(onnx::TensorProto::FLOAT);
  for (const int d : {3, 3, 1, 1}) w->add_dims(d);
  for (const float v : {0.f, 1.f, 0.f, 2.f, -1.f, -1.f, -1.f, -1.f, 2.f}) w->add_float_data(v);
  auto* node = graph->add_node();
  node->set_op_type("Conv");
  auto* kernel = node->add_attribute();
  kernel->set_name("kernel_shape");
  kernel->set_type(onnx::AttributeProto::INTS);
  kernel->add_ints(1);
  kernel->add_ints(1);
  node->add_input("image");
  node->add_input("weights");
  node->add_output("scores");
  std::ofstream out(file, std::ios::binary);
  ASSERT_TRUE(model.SerializeToOstream(&out));
}

TEST(Mine, OnnxPreprocessorRunsAModelBuiltHere) {
  testing::TempDir dir;
  write_colour_model(dir / "colours.onnx");
  core::write_file_atomic(dir / "pre.yaml",
                          "model: colours.onnx\ninput_width: 32\ninput_height: 32\n"
                          "scale: 0.00392156862745098\nswap_rb: true\noutput: scores\n"
                          "classes: [background, hand, bottle]\n");
  const auto pre = open_preprocessor(dir / "pre.yaml", {"bottle", "knife", "spoon"});
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(image, cv::Rect(20, 30, 40, 40), cv::Scalar(0, 0, 255), cv::FILLED);  // red
  cv::rectangle(image, cv::Rect(90, 40, 50, 60), cv::Scalar(255, 0, 0), cv::FILLED);  // blue
  const auto d = pre->detect(image);
  ASSERT_TRUE(d.has_hand());
  ASSERT_TRUE(d.has_object());
  EXPECT_EQ(d.category, "bottle");
  // The network sees a 32 x 32 view of the 160 x 160 square: boxes within a few of its pixels.
  auto near_box = [](const cv::Rect& a, const cv::Rect& b) {
    return std::abs(a.x - b.x) <= 6 && std::abs(a.y - b.y) <= 6 &&
           std::abs(a.br().x - b.br().x) <= 6 && std::abs(a.br().y - b.br().y) <= 6;
  };
  EXPECT_TRUE(near_box(d.hand_box, cv::Rect(20, 30, 40, 40))) << d.hand_box;
  EXPECT_TRUE(near_box(d.object_box, cv::Rect(90, 40, 50, 60))) << d.object_box;

  core::write_file_atomic(dir / "bad.yaml",
                          "model: colours.onnx\ninput_width: 32\ninput_height: 32\n"
                          "classes: [background, hand]\n");
  EXPECT_THROW(open_preprocessor(dir / "bad.yaml", {"bottle"})->detect(image), core::InputError);
  core::write_file_atomic(dir / "nohand.yaml",
                          "model: colours.onnx\ninput_width: 32\ninput_height: 32\n"
                          "classes: [background, person, bottle]\n");
  EXPECT_THROW(open_preprocessor(dir / "nohand.yaml", {"bottle"}), core::InputError);
  EXPECT_THROW(open_preprocessor(dir / "missing.yaml", {"bottle"}), core::InputError);
}

TEST(Mine, GraspErrorIsZeroUpToTheSymmetry) {
  grasp::SurfaceGrasp t;
  t.point = Vector3d(0.03, 0.01, 0.05);
  t.normal = Vector3d(0.95, 0.3, 0).normalized();
  t.offset = 0.01;
  const Vector3d tx = Vector3d(0, 0, 1);
  // Axial about z: the mined grasp turned about the axis is the same grasp.
  const Eigen::Matrix3d R = geometry::axis_rotation(2, 1.1);
  grasp::SurfaceGrasp m = t;
  m.point = R * t.point, m.normal = R * t.normal, m.offset = 0.013;
  auto e = grasp_error(m, R * tx, t, tx, {geometry::Symmetry::Kind::kAxial, 2});
  EXPECT_NEAR(e.position, 0, 1e-12);
  EXPECT_NEAR(e.normal, 0, 1e-7);
  EXPECT_NEAR(e.roll, 0, 1e-7);
  EXPECT_NEAR(e.offset, 0.003, 1e-12);
  // Not so for a mirror symmetry: the turned grasp is elsewhere; the mirrored one is not.
  e = grasp_error(m, R * tx, t, tx, {geometry::Symmetry::Kind::kReflection, 1});
  EXPECT_GT(e.position, 0.01);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(1, 1) = -1;
  m.point = F * t.point, m.normal = F * t.normal;
  e = grasp_error(m, F * tx, t, tx, {geometry::Symmetry::Kind::kReflection, 1});
  EXPECT_NEAR(e.position, 0, 1e-12);
  EXPECT_NEAR(e.normal, 0, 1e-7);
  // A roll of 40 degrees about the normal shows as 40 degrees.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(40 * M_PI / 180, t.normal).toRotationMatrix();
  e = grasp_error(t, turn * tx, t, tx, {geometry::Symmetry::Kind::kReflection, 1});
  EXPECT_NEAR(e.roll * 180 / M_PI, 40, 1e-6);
}

TEST(Mine, ContactDensityPeaksAtTheContacts) {
  const auto box = testing::box_mesh(0.1, 0.1, 0.1);
  const auto d = contact_density(box, {Vector3d(0.05, 0.05, 0.05)}, 0.01);
  ASSERT_EQ(d.size(), 8u);
  EXPECT_DOUBLE_EQ(d[7], 1.0);  // the vertex at (+, +, +)
  for (int v = 0; v < 7; ++v) EXPECT_LT(d[v], 1e-10);
  EXPECT_TRUE(near_matrix(render::heat_colour(0).cast<double>(), Vector3d(0.82, 0.82, 0.82), 1e-6));
}

// The ground truth's own grasps, mined: all on the task part, no error; a wrong category and
// an image without a mined grasp are counted as such.
TEST(Mine, EvaluationOfTheTruthItself) {
  testing::TempDir dir;
  const auto reg = objects::CategoryRegistry::builtin();
  const auto& knife = reg.get("knife", "test");
  core::Rng rng(11);
  const auto lib = objects::Library::create(dir / "lib");
  const auto generated = objects::generate_object(knife, rng);
  const auto entry = lib.add(knife, "knife_0000", "test", generated.mesh, nlohmann::json::object());
  const auto mesh = lib.load(entry);
  const auto& m = mesh.mesh;
  // A grasp 1 cm above the centre of the largest handle face.
  const int handle = knife.part_index("handle", "test");
  std::size_t face = 0;
  double area = 0;
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    if (m.face_parts[f] == handle && geometry::face_area(m, f) > area)
      area = geometry::face_area(m, f), face = f;
  grasp::SurfaceGrasp g;
  const auto& t = m.faces[face];
  g.point = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3;
  g.normal = geometry::face_normal(m, face);
  g.roll = 0.4;
  g.offset = 0.01;
  const Pose T_oh = grasp::hand_pose(hand_model(), g), T_co = random_pose(rng);
  const Pose T_ch = T_co * T_oh;
  auto truth = [&](const std::string& image, const std::string& task) {
    nlohmann::json r = {
        {"image", image}, {"category", "knife"}, {"task", task}, {"mesh_id", "knife_0000"}};
    nlohmann::json wh, wo;
    for (int i = 0; i < 3; ++i) {
      wh.push_back({T_ch(i, 0), T_ch(i, 1), T_ch(i, 2)});
      wo.push_back({T_co(i, 0), T_co(i, 1), T_co(i, 2)});
    }
    r["W_H"] = wh, r["W_O"] = wo;
    r["p_H"] = {T_ch(0, 3), T_ch(1, 3), T_ch(2, 3)};
    r["p_O"] = {T_co(0, 3), T_co(1, 3), T_co(2, 3)};
    return r.dump() + "\n";
  };
  core::write_file_atomic(dir / "truth.jsonl", truth("a.png", "cut") + truth("b.png", "cut") +
                                                   truth("c.png", "handover"));
  const nlohmann::json mined = {
      {"image", "a.png"},
      {"line", 1},
      {"status", "mined"},
      {"category", "knife"},
      {"task", "cut"},
      {"mesh_id", "knife_0000"},
      {"grasp", grasp::to_json(grasp::surface_grasp(hand_model(), m, T_oh))},
      {"T_object_hand", geometry::pose_to_json(T_oh)}};
  nlohmann::json wrong = mined;
  wrong["image"] = "b.png", wrong["category"] = "spoon";
  for (const auto& c : reg.all()) {
    fs::create_directories(dir / "out" / "grasps" / c.name);
    for (const auto& task : c.tasks) {
      std::string lines;
      if (c.name == "knife" && task == "cut") lines = mined.dump() + "\n";
      if (c.name == "spoon" && task == "stir") lines = wrong.dump() + "\n";
      core::write_file_atomic(dir / "out" / "grasps" / c.name / (task + ".jsonl"), lines);
    }
  }
  const auto rows = evaluate_mining(dir / "out", dir / "truth.jsonl", dir / "lib", reg,
                                    grasp::Rules::builtin(reg));
  ASSERT_EQ(rows.size(), 7u);
  const auto& cut = rows[2];
  ASSERT_EQ(cut.category + "/" + cut.task, "knife/cut");
  EXPECT_EQ(cut.images, 2);
  EXPECT_EQ(cut.mined, 2);
  EXPECT_EQ(cut.wrong_category, 1);
  EXPECT_EQ(cut.on_part, 1);
  EXPECT_NEAR(cut.position_mm, 0, 1e-6);
  EXPECT_NEAR(cut.normal_deg, 0, 1e-4);
  EXPECT_NEAR(cut.roll_deg, 0, 1e-4);
  EXPECT_NEAR(cut.offset_mm, 0, 1e-6);
  EXPECT_GT(cut.part_area, 0.05);
  EXPECT_LT(cut.part_area, 0.95);
  EXPECT_EQ(rows[3].images, 1);  // knife / handover
  EXPECT_EQ(rows[3].mined, 0);
  EXPECT_EQ(rows.back().images, 3);
  EXPECT_NE(evaluation_markdown(rows).find("| knife | cut | 2 | 2 | 1 | 50 % (1) |"),
            std::string::npos);
  fs::remove(dir / "out" / "grasps" / "knife" / "cut.jsonl");
  EXPECT_THROW(evaluate_mining(dir / "out", dir / "truth.jsonl", dir / "lib", reg,
                               grasp::Rules::builtin(reg)),
               core::InputError);
}

}  // namespace
}  // namespace tograsp::mine
