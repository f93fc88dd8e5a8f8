#pragma once
// The Python module's Models: a models folder whose networks load on first use and are kept,
// and the records its grasp() returns (python/bind_*.cpp bind its methods).
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tograsp/hands/detect.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/objects/category.hpp"
#include "tograsp/robot/pipeline.hpp"
#include "tograsp/robot/scorer.hpp"

namespace tograsp::python {

namespace fs = std::filesystem;

struct Grasp {
  Eigen::Matrix4d pose, T_camera_gripper, T_object_gripper, T_base_gripper;
  double opening = 0;
  float task = 0, stability = 0, score = 0;
  Eigen::Vector3d point, normal;
  double roll = 0, offset = 0;
  std::vector<double> joints;
};

struct GraspResult {
  std::string category, task, found_by;
  std::string choice;  // robot::GraspOutcome::choice: which cluster and why, when one was weighed
  std::vector<Grasp> grasps;
  bool fallback = false;
  std::vector<std::pair<std::string, double>> seconds;
  std::vector<std::pair<std::string, int>> counts;
  Eigen::Matrix4d T_input_camera, T_camera_object;
  int object_points = 0;
  std::optional<int> tag_id;
};

// Every call is thread-safe: each model loads once, under a lock, and is kept.
class Models {
 public:
  // `path` (default $TOGRASP_MODELS, else the shipped models/). MissingFile when it does not
  // exist, InputError when it is not a folder.
  explicit Models(const std::optional<fs::path>& path);
  const fs::path& path() const { return dir_; }

  // The robot side on one view (robot::grasp_in_view) with the models' scorers.
  GraspResult grasp(const robot::View& view, const robot::GraspRequest& rq,
                    const grasp::Gripper& gripper, const robot::RobotConfig& robot,
                    const std::string& where);
  // Per face: TOG-T's suitability for the task, TOG-S's stability (the best over rolls).
  std::pair<std::vector<float>, std::vector<float>> regions(const geometry::Mesh& mesh,
                                                            const std::string& category,
                                                            const std::string& task,
                                                            const grasp::Gripper& g, int rolls,
                                                            bool force);
  // HOPS on `library` (default <models>/library, made when missing).
  const nets::HopsPredictor& hops(const std::optional<fs::path>& library);
  // A miner per set of options, the models loaded once each.
  mine::ImageMiner& miner(const std::string& hand, double fov, double min_probability,
                          double max_offset, const std::optional<fs::path>& library);
  const hands::Detector& detector(bool full, int max_hands);
  const objects::CategoryRegistry& categories() const { return categories_; }

 private:
  // `library`, or the release library beside the models (made when missing).
  fs::path library_or_release(const std::optional<fs::path>& library);

  fs::path dir_;
  objects::CategoryRegistry categories_ = objects::CategoryRegistry::builtin();
  std::mutex mutex_;
  robot::ScorerCache scorers_;
  std::unique_ptr<nets::HopsPredictor> hops_;
  fs::path hops_library_;
  std::map<std::pair<bool, int>, std::unique_ptr<hands::Detector>> detectors_;
  std::map<std::string, std::unique_ptr<mine::ImageMiner>> miners_;
};

// The models `tograsp.hands.detect` uses without a Models: the shipped ones, loaded once.
Models& default_models_instance();

}  // namespace tograsp::python
