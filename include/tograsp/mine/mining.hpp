#pragma once
// Mining task-oriented human grasps from an activity image set (paper Sec. III-A4, III-B):
// per labelled image, pre-process (hand and object masks, category) -> HOPS (hand, object with
// the hand, refined hand) -> the retrieved library mesh -> the hand pose in the object frame,
// T_object_hand = T_camera_object^-1 T_camera_hand -> g = (n, omega, s) (grasp/representation).
// Every image ends as a mined grasp or a rejection with its reason (docs/mining.md).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/nets/hops_options.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::mine {

struct MineOptions {
  std::filesystem::path images, labels, out;
  std::filesystem::path hops_model;    // a HOPS model directory (last.pt)
  std::filesystem::path preprocessor;  // a segmentation model directory or an ONNX .yaml
  // Real photos: MediaPipe Hands' models (models/mediapipe). When set, the hand comes from
  // MediaPipe (our hand fitted to its landmarks is what HOPS's object branch sees and what the
  // grasp is made of), the object mask is grown from it, and the category is the one the task
  // names (`preprocessor` unused). docs/hands.md.
  std::filesystem::path mediapipe;
  std::filesystem::path library;  // the meshes to retrieve from
  double fov_deg = 50;            // horizontal field of view of the images
  // How the mesh is chosen (nets::kRetrievalTemperature; 0: the paper's nearest neighbour).
  double retrieval_temperature = nets::kRetrievalTemperature;
  double min_probability = 0.05;  // retrieval probability below which an image is rejected
  double max_offset = 0.05;       // metres: |s| beyond which the hand is not at the object
  bool contact_depth = true;      // settle the hand's depth on the object (settle_depth)
  // Categories whose ends the hand decides (settle_ends). Knives only: on a validation activity
  // set it put the release HOPS's cut grasps on the handle 84 % of the time instead of 34 %, and
  // turned spoons and bottles the wrong way (docs/mining.md).
  std::set<std::string> turn_ends = {"knife"};
  // Categories whose ends the image decides (end_agreement with the segmentation's tip
  // probabilities), where the model has tip classes; before turn_ends, whose contact cost then
  // only chooses among the turns that agree with the image. Knives: with the release
  // segmentation (metal blades) it put knife handover grasps on the blade 56 % of the time on
  // the validation activity set instead of 12 %, cut grasps on the handle 73 % instead of 80 %,
  // and the TOG-T trained on what it mined scores AUC 0.73 instead of 0.63 on the test split
  // (means of four training runs; docs/mining.md).
  std::set<std::string> image_ends = {"knife"};
  int overlay_every = 0;  // an overlay PNG for every n-th image (0: none)
  int chunk = 64;         // images per output chunk (the unit of resume and shards)
  int shard_index = 0, shard_count = 1;
  bool resume = false;
};

struct MineStats {
  int images = 0, chunks = 0, chunks_written = 0, chunks_skipped = 0;
  int mined = 0, rejected = 0;  // over the whole set, once complete
  bool complete = false;        // every chunk is there and the outputs are written
};

// The models of a models folder (`--models`): <models>/hops, `preprocess` if given, else
// <models>/preprocess.yaml or <models>/seg, and with `hand` "mediapipe" <models>/mediapipe.
// Throws InputError for another hand than "hops" or "mediapipe", or a pre-processor with it.
void use_models(MineOptions& options, const std::filesystem::path& models, const std::string& hand,
                const std::filesystem::path& preprocess = {});

// Mining images held in memory (the Python module's Models.mine): the models loaded once, each
// call a batch through HOPS. Uses the options' models, library, fov_deg, thresholds and ends
// (not images, labels, out, overlays, chunks or shards). One record per image, as a run's
// chunks hold them (docs/formats.md): "status" "mined" with "grasp", "part", "category",
// "mesh_id", poses; or "rejected" with "rejection" and "reason".
class ImageMiner {
 public:
  // Throws InputError as mine does for missing or mismatched models.
  ImageMiner(const MineOptions& options, const objects::CategoryRegistry& categories);
  ~ImageMiner();
  ImageMiner(const ImageMiner&) = delete;
  ImageMiner& operator=(const ImageMiner&) = delete;
  // `images` BGR 8-bit, `tasks` one per image, `names` (optional) the records' "image".
  // Throws InputError when the counts differ or a task is no category's.
  std::vector<nlohmann::json> mine(const std::vector<cv::Mat>& images,
                                   const std::vector<std::string>& tasks,
                                   const std::vector<std::string>& names = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs the chunks of this shard, then, when every chunk of the set is present (from any
// shard), writes the outputs: grasps/<category>/<task>.jsonl, rejected.jsonl, summary.md,
// distribution/<category>_<task>.{png,ply}; overlays/<line>.png as the chunks are mined. Throws
// InputError for bad labels, models or options, and for an output folder of another run or with
// chunks but no --resume.
MineStats mine(const MineOptions& options, const objects::CategoryRegistry& categories);

// The outputs of a run whose `chunks` chunks are all in `out` (for instance merged from shards
// on several machines), from its mine.json. Throws InputError if that or a chunk is missing.
MineStats finish(const std::filesystem::path& out, int chunks,
                 const objects::CategoryRegistry& categories);

// The hand pose in the object frame from camera-frame poses: T_camera_object^-1 T_camera_hand.
geometry::Pose object_frame(const geometry::Pose& T_camera_object,
                            const geometry::Pose& T_camera_hand);

// The hand moved along its viewing ray (its pixel kept, depth times a factor in
// [1 - range, 1 + range]) to where its virtual contacts lie nearest the object's surface: the
// sum over pads of min(|signed distance|, 15 mm), minimised on a 1 % grid. Depth is what an
// image tells least; a holding hand touches the object. `field`: the mesh's, object frame.
// `scale` receives the factor, `cost` the minimised sum (metres). Returns the new T_camera_hand.
geometry::Pose settle_depth(const hand::HandModel& hand, const hand::Beta& beta,
                            const geometry::Pose& T_camera_hand,
                            const geometry::Pose& T_camera_object,
                            const geometry::DistanceField& field, double range = 0.3,
                            double* scale = nullptr, double* cost = nullptr);

struct Settled {
  geometry::Pose T_camera_object, T_camera_hand;
  double scale = 1;
  int turn = 0;               // index into the turns (0: the orientation as predicted)
  std::vector<double> costs;  // the contact cost of each turn (metres)
};
// The object's orientation among `turns` (object-frame rotations, the identity first:
// geometry::end_turns, or the identity alone to keep the prediction) whose settled hand
// (settle_depth over `range`) touches the mesh best; a turn must lower the contact cost by more
// than `margin` metres to replace the prediction. An image rarely tells a thin object's ends
// apart; the shape of a holding hand does.
Settled settle_ends(const hand::HandModel& hand, const hand::Beta& beta,
                    const geometry::Pose& T_camera_hand, const geometry::Pose& T_camera_object,
                    const geometry::DistanceField& field, const std::vector<Eigen::Matrix3d>& turns,
                    double range, double margin = 0.002);

// How well each of `turns` (object-frame rotations, as for settle_ends) puts the object's ends
// where the image sees them: over the `surface` points (object frame) that project (`camera`,
// the image's) onto `object_mask` (CV_8U, non-zero inside), the mean of `tip` (CV_32F, the
// probability of the tip half, Detection::tip) for points on the far half of `main_axis` (beyond
// the points' mid-extent) and of 1 - tip for the others. NaN for a turn that puts fewer than 10
// points on the mask. Throws InputError for masks of another size than tip.
std::vector<double> end_agreement(const std::vector<Eigen::Vector3d>& surface, int main_axis,
                                  const geometry::Pose& T_camera_object,
                                  const std::vector<Eigen::Matrix3d>& turns,
                                  const render::Camera& camera, const cv::Mat& object_mask,
                                  const cv::Mat& tip);

}  // namespace tograsp::mine
