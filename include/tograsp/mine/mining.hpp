#pragma once
// Mining task-oriented human grasps from an activity image set (paper Sec. III-A4, III-B):
// per labelled image, pre-process (hand and object masks, category) -> HOPS (hand, object with
// the hand, refined hand) -> the retrieved library mesh -> the hand pose in the object frame,
// T_object_hand = T_camera_object^-1 T_camera_hand -> g = (n, omega, s) (grasp/representation).
// Every image ends as a mined grasp or a rejection with its reason (docs/mining.md).
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

#include "tograsp/dataset/mined.hpp"
#include "tograsp/nets/hops_options.hpp"
#include "tograsp/objects/category.hpp"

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
  // Categories whose ends the hand decides (settle_ends); knives by default, the choice
  // measured in docs/mining.md.
  std::set<std::string> turn_ends = {"knife"};
  // Categories whose ends the image decides (end_agreement with the segmentation's tip
  // probabilities), where the model has tip classes; before turn_ends, whose contact cost then
  // only chooses among the turns that agree with the image (docs/mining.md).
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
// chunks hold them (dataset/mined.hpp).
class ImageMiner {
 public:
  // Throws InputError as mine does for missing or mismatched models.
  ImageMiner(const MineOptions& options, const objects::CategoryRegistry& categories);
  ~ImageMiner();
  ImageMiner(const ImageMiner&) = delete;
  ImageMiner& operator=(const ImageMiner&) = delete;
  // `images` BGR 8-bit, `tasks` one per image, `names` (optional) the records' "image".
  // Throws InputError when the counts differ or a task is no category's.
  std::vector<dataset::MinedRecord> mine(const std::vector<cv::Mat>& images,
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

}  // namespace tograsp::mine
