#pragma once
// The per-image pipeline of mining (private to mine/): pre-process, HOPS in batches, settle the
// hand on the retrieved mesh, g. mining.cpp runs it over chunks; ImageMiner over images in memory.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tograsp/dataset/activity.hpp"
#include "tograsp/dataset/mined.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/hands/fit.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/mine/preprocess.hpp"
#include "tograsp/nets/hops_predict.hpp"

namespace tograsp::mine {

// A retrieved mesh with what settling needs of it, loaded once per run.
struct KnownMesh {
  geometry::Mesh mesh;
  geometry::DistanceField field;         // for settle_depth
  std::vector<Eigen::Vector3d> surface;  // for end_agreement
};

class Miner {
 public:
  // Throws InputError for missing or mismatched models.
  Miner(const MineOptions& o, const objects::CategoryRegistry& reg);

  // The records of one chunk, one per image, in order; overlays drawn as the options ask.
  // `pixels`: the images themselves, instead of reading them (one per image).
  std::vector<dataset::MinedRecord> run(const std::vector<dataset::ActivityImage>& images,
                                        const std::vector<cv::Mat>* pixels = nullptr);
  // Logs the mean milliseconds per image of each stage over `images` images.
  void log_timings(int images) const;

 private:
  // What the image says of a record's object, kept for settling.
  struct Seen {
    render::Camera camera;  // the image's
    cv::Mat object_mask, tip;
    std::optional<hands::HandFit> fit;  // our hand fitted to MediaPipe's (image camera)
  };
  enum Stage { kRead, kPreprocess, kNetworkInput, kHops, kGrasp, kStages };

  bool overlay(const dataset::ActivityImage& a) const;
  void append_hand(dataset::Batch& b, const hands::HandFit& fit,
                   const render::Camera& input_camera) const;
  void settle(std::vector<dataset::MinedRecord>& records, const dataset::Batch& batch,
              const std::vector<std::size_t>& waiting, const std::vector<std::string>& categories,
              const std::vector<render::Camera>& cameras, const std::vector<Seen>& seen);
  const KnownMesh& mesh(const std::string& category, const std::string& id);

  const MineOptions& o_;
  const objects::CategoryRegistry& reg_;
  nets::HopsPredictor predictor_;
  std::unique_ptr<Preprocessor> pre_;
  std::map<std::string, KnownMesh> meshes_;
  double seconds_[kStages] = {};
};

// The overlay picture of one image (masks' outlines, the retrieved mesh at its pose, the hand's
// keypoints, the outcome) written to <out>/overlays/<line>.png. `mesh`: the record's, or null.
void draw_overlay(const MineOptions& o, const dataset::ActivityImage& a, const cv::Mat& image,
                  const Detection& d, const dataset::MinedRecord& rec, const geometry::Mesh* mesh,
                  const hand::HandModel& hand);
// A 4-wide sheet of the first 16 overlays of <out>/overlays as <out>/overlays.png; the Markdown
// that shows it, or "" when there are none.
std::string overlay_sheet(const std::filesystem::path& out);

}  // namespace tograsp::mine
