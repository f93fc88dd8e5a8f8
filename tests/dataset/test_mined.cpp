#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/dataset/mined.hpp"

namespace tograsp::dataset {
namespace {

using nlohmann::json;
using tograsp::testing::TempDir;

MinedRecord mined_example() {
  MinedRecord r;
  r.image = "sub/a b.png", r.line = 7, r.task = "cut", r.grasp_type = 17;
  r.hand_box = std::array<int, 4>{1, 2, 30, 40};
  r.hand_score = 0.9, r.object_box = std::array<int, 4>{5, 6, 70, 80}, r.object_score = 0.8;
  r.category = "knife", r.category_from_task = true;
  r.hand_fit = MinedHandFit{0.004, 3.5, 1.1};
  r.mesh_id = "knife_0003", r.probability = 0.6;
  geometry::Pose T = geometry::Pose::Identity();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.7);
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  r.T_camera_object_hops = r.T_camera_hand = r.T_camera_object = r.T_camera_hand_settled = T;
  r.T_object_hand = T.inverse();
  r.end_agreement = std::vector<double>{0.7, std::numeric_limits<double>::quiet_NaN()};
  r.hand_depth_scale = 0.97, r.end_turn = 1, r.end_costs = {0.01, 0.004}, r.end_cue = "image";
  r.beta = hand::Beta::Constant(0.25);
  grasp::SurfaceGrasp g;
  g.point = Eigen::Vector3d(0.01, 0.02, 0.03), g.offset = 0.012;
  r.grasp = g, r.part = "handle", r.confidence = 0.432, r.mined = true;
  return r;
}

// Through JSON and back, every field is kept to the bit, and the JSON is the same again.
TEST(MinedRecord, RoundTripsEveryField) {
  const MinedRecord r = mined_example();
  const json j = to_json(r);
  EXPECT_EQ(j.at("status"), "mined");
  EXPECT_EQ(j.at("category_from"), "task");
  EXPECT_TRUE(j.at("end_agreement")[1].is_null());
  EXPECT_FALSE(j.contains("rejection"));
  const MinedRecord back = mined_record_from_json(json::parse(j.dump()), "test");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.image, r.image);
  EXPECT_EQ(back.line, 7);
  EXPECT_TRUE(back.category_from_task);
  EXPECT_EQ(*back.hand_box, (std::array<int, 4>{1, 2, 30, 40}));
  EXPECT_TRUE(std::isnan((*back.end_agreement)[1]));
  EXPECT_EQ(*back.end_turn, 1);
  EXPECT_DOUBLE_EQ(back.hand_fit->reprojection_px, 3.5);
  EXPECT_TRUE(back.T_object_hand->matrix().isApprox(r.T_object_hand->matrix(), 1e-15));
  EXPECT_DOUBLE_EQ(back.grasp->offset, 0.012);
  EXPECT_DOUBLE_EQ((*back.beta)(20), 0.25);
}

// A rejection early on holds only what was known; the absent fields stay absent.
TEST(MinedRecord, RejectionsKeepOnlyWhatWasKnown) {
  MinedRecord r;
  r.image = "x.png", r.line = 1, r.task = "pour";
  r.hand_box = std::array<int, 4>{0, 0, 10, 10}, r.hand_score = 0.5;
  r.reject("no_object", "no object found");
  const json j = to_json(r);
  EXPECT_EQ(j.at("status"), "rejected");
  EXPECT_EQ(j.at("rejection"), "no_object");
  for (const char* absent : {"category", "grasp", "mesh_id", "probability", "end_turn", "beta"})
    EXPECT_FALSE(j.contains(absent)) << absent;
  const MinedRecord back = mined_record_from_json(j, "test");
  EXPECT_FALSE(back.mined);
  EXPECT_EQ(back.reason, "no object found");
  EXPECT_FALSE(back.object_box.has_value());
}

// A bad record is refused naming the file, the record and the field.
TEST(MinedRecord, RefusesBadRecordsByField) {
  TempDir tmp;
  json good = to_json(mined_example());
  auto refused = [&](const json& j, const std::string& field) {
    std::ofstream(tmp / "r.jsonl") << to_json(mined_example()).dump() << "\n" << j.dump() << "\n";
    try {
      read_mined_records(tmp / "r.jsonl");
      ADD_FAILURE() << "accepted: " << j.dump();
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("r.jsonl record 2"), std::string::npos) << what;
      EXPECT_NE(what.find(field), std::string::npos) << what;
    }
  };
  json j = good;
  j["status"] = "maybe";
  refused(j, "status");
  j = good;
  j.erase("grasp");
  refused(j, "status");  // a mined record without g
  j = good;
  j["beta"] = {1, 2};
  refused(j, "beta");
  j = good;
  j["line"] = "seven";
  refused(j, "line");
  j = good;
  j["hand_box"] = {1, 2};
  refused(j, "hand_box");
  refused(json::array({1}), "mined record");
}

}  // namespace
}  // namespace tograsp::dataset
