#pragma once
// A mined record: what mining made of one labelled activity image, a grasp or a rejection with
// its reason (docs/formats.md, "Mined grasps"). Written by mine/, read by nets/ (TOG-T's data),
// mine/evaluate and the Python module; the JSON lines of a mining run's chunks and grasps/.
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/hand/hand_model.hpp"

namespace tograsp::dataset {

struct MinedHandFit {  // our hand fitted to MediaPipe's landmarks (hands::HandFit)
  double keypoint_error_m = 0, reprojection_px = 0, landmark_scale = 1;
};

struct MinedRecord {
  // The label line.
  std::string image;  // relative to the image folder (or the caller's name for it)
  int line = 0;
  std::string task;
  int grasp_type = 0;
  // The outcome: mined, or rejected with a code (docs/mining.md) and a sentence.
  bool mined = false;
  std::string rejection, reason;
  // Pre-processing; a field is absent when mining stopped before it.
  std::optional<std::array<int, 4>> hand_box, object_box;  // x, y, width, height (pixels)
  std::optional<double> hand_score, object_score;
  std::string category;             // empty before it is known
  bool category_from_task = false;  // the task named it, not the pre-processor
  std::optional<MinedHandFit> hand_fit;
  // HOPS and retrieval (camera frame of the image, metres).
  std::string mesh_id;
  std::optional<double> probability;
  std::optional<geometry::Pose> T_camera_object_hops, T_camera_hand;
  // Settling the hand on the mesh (mine/settle.hpp).
  std::optional<std::vector<double>> end_agreement;  // per turn, NaN where it could not judge
  std::optional<double> hand_depth_scale;
  std::optional<int> end_turn;
  std::vector<double> end_costs;  // metres, with end_turn
  std::string end_cue;            // "image" or "contact", with end_turn
  std::optional<geometry::Pose> T_camera_object, T_camera_hand_settled, T_object_hand;
  std::optional<hand::Beta> beta;
  std::optional<grasp::SurfaceGrasp> grasp;  // g in the retrieved mesh's frame
  std::string part;                          // the retrieved mesh's part under g, if it has parts
  std::optional<double> confidence;          // mined: detection times retrieval probability

  // Marks the record rejected with `code` and `reason`.
  void reject(const std::string& code, const std::string& why);
};

nlohmann::json to_json(const MinedRecord& r);
// Throws InputError naming `where` and the field for a missing or malformed one; a mined record
// must hold category, mesh_id, T_object_hand and grasp.
MinedRecord mined_record_from_json(const nlohmann::json& j, const std::string& where);
// Every record of a JSON-lines file. Throws InputError naming the file and the record.
std::vector<MinedRecord> read_mined_records(const std::filesystem::path& file);

}  // namespace tograsp::dataset
