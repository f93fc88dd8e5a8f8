#pragma once
// Synthetic hand-object samples for HOPS (paper Sec. III-A, IV): a library object in a random
// egocentric pose with one of its human grasps, ray-cast, with the images X, X_H^c, X_O,
// X_O^c and every label the networks need (docs/formats.md).
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tograsp/grasp/planner.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::dataset {

inline constexpr int kDatasetFormat = 1;
// Values of Sample::mask.
inline constexpr int kMaskObject = 1, kMaskHand = 2, kMaskObjectTip = 3;

struct SynthConfig {
  int image_size = 128;                            // X and X_O, square
  int crop_size = 64;                              // X_H^c and X_O^c, square
  double fov_deg = 50;                             // horizontal field of view
  double min_distance = 0.25, max_distance = 0.7;  // object centre, metres along the view axis
  int shard_size = 256;                            // samples per shard
  std::filesystem::path backgrounds;  // optional folder of images; procedural backgrounds if empty

  nlohmann::json to_json() const;
  // Throws InputError naming the field for out-of-range values.
  void check() const;
};

struct Sample {
  int index = 0;
  std::string split, category, object_id, rule;
  int grasp = 0;                                   // which grasp of the object's file
  cv::Mat x, hand_crop, object_only, object_crop;  // X, X_H^c, X_O, X_O^c (BGR)
  // CV_8U of X's size, visible pixels: 0 background, 1 object, 2 hand, 3 object on the far half
  // of its main axis (the tip, bowl or cap end: geometry::main_axis)
  cv::Mat mask;
  geometry::Pose T_camera_hand, T_camera_object;
  hand::Beta beta;
  hand::Keypoints keypoints;                         // camera frame, metres
  std::array<Eigen::Vector2d, hand::kKeypoints> uv;  // pixels of X
  cv::Rect hand_box, object_box;                     // tight boxes in X
  cv::Rect hand_crop_box, object_crop_box;           // the square boxes cropped (may leave X)
  double hand_visible = 0, object_visible = 0;       // fractions of each silhouette not occluded
  double fx = 0, fy = 0, cx = 0, cy = 0;

  nlohmann::json labels() const;  // everything but the images
};

struct GraspSet {
  objects::ObjectEntry entry;
  geometry::Mesh mesh;
  std::string rule;
  std::vector<grasp::HumanGrasp> grasps;
  int main_axis = 2;        // of the category's symmetry (geometry::main_axis)
  std::vector<bool> metal;  // per part of `mesh`: the category lists it as metal
};

// The objects of `lib` that have grasps under `grasps_dir` (<category>/<id>.jsonl files).
// Throws InputError for grasp files naming objects the library lacks, or when none is found.
std::vector<GraspSet> load_grasp_sets(const objects::Library& lib,
                                      const objects::CategoryRegistry& reg,
                                      const std::filesystem::path& grasps_dir);

// The square of side max(2, w, h) centred on `box`: what square_crop cuts.
cv::Rect square_box(const cv::Rect& box);

// The crops X_H^c and X_O^c: square_box(box) cut from `image`, white beyond the image, resized
// to size x size. `used` receives that square in pixels of `image`.
cv::Mat square_crop(const cv::Mat& image, const cv::Rect& box, int size, cv::Rect* used = nullptr);

// Which of `set_count` grasp sets sample `index` shows (its stream's first draw), so that
// split counts are known without rendering.
int object_of_sample(std::uint64_t seed, int index, int set_count);

class SampleGenerator {
 public:
  SampleGenerator(std::vector<GraspSet> sets, const hand::HandModel& hand,
                  const SynthConfig& config, std::uint64_t seed);
  ~SampleGenerator();
  // Sample `index`, the same bytes for the same seed and index. Thread-compatible: use one
  // generator per thread.
  Sample generate(int index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tograsp::dataset
