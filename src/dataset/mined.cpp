#include "tograsp/dataset/mined.hpp"

#include <cmath>
#include <limits>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::dataset {

using core::InputError;
using nlohmann::json;

void MinedRecord::reject(const std::string& code, const std::string& why) {
  mined = false;
  rejection = code;
  reason = why;
}

json to_json(const MinedRecord& r) {
  json j = {{"image", r.image},
            {"line", r.line},
            {"task", r.task},
            {"grasp_type", r.grasp_type},
            {"status", r.mined ? "mined" : "rejected"}};
  if (!r.mined) j["rejection"] = r.rejection, j["reason"] = r.reason;
  auto put = [&j](const char* key, const auto& value) {
    if (value) j[key] = *value;
  };
  auto put_pose = [&j](const char* key, const std::optional<geometry::Pose>& T) {
    if (T) j[key] = geometry::pose_to_json(*T);
  };
  put("hand_box", r.hand_box);
  put("hand_score", r.hand_score);
  put("object_box", r.object_box);
  put("object_score", r.object_score);
  if (!r.category.empty()) j["category"] = r.category;
  if (r.category_from_task) j["category_from"] = "task";
  if (r.hand_fit)
    j["hand_fit"] = {{"keypoint_error_m", r.hand_fit->keypoint_error_m},
                     {"reprojection_px", r.hand_fit->reprojection_px},
                     {"landmark_scale", r.hand_fit->landmark_scale}};
  if (!r.mesh_id.empty()) j["mesh_id"] = r.mesh_id;
  put("probability", r.probability);
  put_pose("T_camera_object_hops", r.T_camera_object_hops);
  put_pose("T_camera_hand", r.T_camera_hand);
  if (r.end_agreement) {
    j["end_agreement"] = json::array();
    for (double a : *r.end_agreement)
      j["end_agreement"].push_back(std::isfinite(a) ? json(a) : json());
  }
  put("hand_depth_scale", r.hand_depth_scale);
  if (r.end_turn)
    j["end_turn"] = *r.end_turn, j["end_costs"] = r.end_costs, j["end_cue"] = r.end_cue;
  put_pose("T_camera_object", r.T_camera_object);
  put_pose("T_camera_hand_settled", r.T_camera_hand_settled);
  put_pose("T_object_hand", r.T_object_hand);
  if (r.beta) j["beta"] = std::vector<double>(r.beta->data(), r.beta->data() + hand::kJoints);
  if (r.grasp) j["grasp"] = grasp::to_json(*r.grasp);
  if (!r.part.empty()) j["part"] = r.part;
  put("confidence", r.confidence);
  return j;
}

MinedRecord mined_record_from_json(const json& j, const std::string& where) {
  MinedRecord r;
  std::string field;
  auto has = [&](const char* key) {
    field = key;
    return j.contains(key) && !j[key].is_null();
  };
  auto pose = [&](const char* key) -> std::optional<geometry::Pose> {
    if (!has(key)) return std::nullopt;
    return geometry::pose_from_json(j[key], where + ": " + key);
  };
  try {
    if (!j.is_object()) throw InputError(where, "", "a mined record (a JSON object)");
    field = "image", r.image = j.at("image").get<std::string>();
    field = "line", r.line = j.at("line").get<int>();
    field = "task", r.task = j.at("task").get<std::string>();
    if (has("grasp_type")) r.grasp_type = j[field].get<int>();
    field = "status";
    const std::string status = j.at("status").get<std::string>();
    if (status != "mined" && status != "rejected")
      throw InputError(where, "status", "\"mined\" or \"rejected\"");
    r.mined = status == "mined";
    if (!r.mined) {
      field = "rejection", r.rejection = j.at("rejection").get<std::string>();
      if (has("reason")) r.reason = j[field].get<std::string>();
    }
    if (has("hand_box")) r.hand_box = j[field].get<std::array<int, 4>>();
    if (has("hand_score")) r.hand_score = j[field].get<double>();
    if (has("object_box")) r.object_box = j[field].get<std::array<int, 4>>();
    if (has("object_score")) r.object_score = j[field].get<double>();
    if (has("category")) r.category = j[field].get<std::string>();
    r.category_from_task = j.value("category_from", "") == "task";
    if (has("hand_fit"))
      r.hand_fit = MinedHandFit{j[field].at("keypoint_error_m").get<double>(),
                                j[field].at("reprojection_px").get<double>(),
                                j[field].at("landmark_scale").get<double>()};
    if (has("mesh_id")) r.mesh_id = j[field].get<std::string>();
    if (has("probability")) r.probability = j[field].get<double>();
    r.T_camera_object_hops = pose("T_camera_object_hops");
    r.T_camera_hand = pose("T_camera_hand");
    if (has("end_agreement")) {
      r.end_agreement.emplace();
      for (const auto& a : j[field])
        r.end_agreement->push_back(a.is_null() ? std::numeric_limits<double>::quiet_NaN()
                                               : a.get<double>());
    }
    if (has("hand_depth_scale")) r.hand_depth_scale = j[field].get<double>();
    if (has("end_turn")) {
      r.end_turn = j[field].get<int>();
      field = "end_costs", r.end_costs = j.at(field).get<std::vector<double>>();
      field = "end_cue", r.end_cue = j.at(field).get<std::string>();
    }
    r.T_camera_object = pose("T_camera_object");
    r.T_camera_hand_settled = pose("T_camera_hand_settled");
    r.T_object_hand = pose("T_object_hand");
    if (has("beta")) {
      const auto b = j[field].get<std::vector<double>>();
      if (b.size() != static_cast<std::size_t>(hand::kJoints))
        throw InputError(where, "beta", std::to_string(hand::kJoints) + " joint angles");
      r.beta = Eigen::Map<const hand::Beta>(b.data());
    }
    if (has("grasp")) r.grasp = grasp::surface_grasp_from_json(j[field], where);
    if (has("part")) r.part = j[field].get<std::string>();
    if (has("confidence")) r.confidence = j[field].get<double>();
  } catch (const json::exception&) {
    throw InputError(where, field, "a field of a mined record (docs/formats.md)");
  }
  if (r.mined && (r.category.empty() || r.mesh_id.empty() || !r.T_object_hand || !r.grasp))
    throw InputError(where, "status",
                     "category, mesh_id, T_object_hand and grasp in a mined record");
  return r;
}

std::vector<MinedRecord> read_mined_records(const std::filesystem::path& file) {
  std::vector<MinedRecord> out;
  const auto lines = core::read_jsonl(file);
  out.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i)
    out.push_back(
        mined_record_from_json(lines[i], file.string() + " record " + std::to_string(i + 1)));
  return out;
}

}  // namespace tograsp::dataset
