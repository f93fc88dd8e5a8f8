#pragma once
// HOPS inference as the paper runs it (Sec. III-A4): the hand without the object, the object
// with that hand, the hand refined with the object; then the object's mesh retrieved among the
// library meshes of its category by the precomputed embeddings delta(M_V). No LibTorch here.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tograsp/dataset/network_input.hpp"
#include "tograsp/dataset/reader.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/nets/hops_options.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/render/renderer.hpp"

namespace tograsp::nets {

struct HopsPrediction {
  geometry::Pose T_camera_hand;          // initial hand, without the object (metres)
  hand::Beta beta;                       // its joint angles (radians, within the limits)
  geometry::Pose T_camera_hand_refined;  // refined with the object (= initial without refinement)
  hand::Beta beta_refined;
  geometry::Pose T_camera_object;
  std::string category, mesh_id;  // the retrieved library mesh
  double probability = 0;         // the best match's probability, sigmoid of its logit
};

// The candidate retrieval chooses from its match `logits` and their `f1` (geometry::pairwise_f1) at
// `temperature` (kRetrievalTemperature, hops_options.hpp). Throws InputError without candidates or,
// with a temperature, for an F1 matrix of another size.
std::size_t expected_f1_choice(const std::vector<double>& logits, const std::vector<double>& f1,
                               double temperature);

class HopsPredictor {
 public:
  // Loads <model>/last.pt and encodes the voxel grids of `library` outside its test split (the
  // retrieval candidates: a held-out object is never its own match), with their pairwise F1
  // when `retrieval_temperature` > 0. Throws InputError for a missing or mismatched checkpoint
  // or library, or a negative temperature.
  HopsPredictor(const std::filesystem::path& model, const std::filesystem::path& library,
                double retrieval_temperature = kRetrievalTemperature);
  ~HopsPredictor();
  HopsPredictor(const HopsPredictor&) = delete;
  HopsPredictor& operator=(const HopsPredictor&) = delete;

  const HopsOptions& options() const;
  // The camera the model was trained with: options().image_size square, options().fov_deg.
  render::Camera camera() const;
  const hand::HandModel& hand() const;
  const objects::Library& library() const;
  // One prediction per sample of `batch` (labels unused); sample i is matched against the
  // meshes of categories[i]. Throws InputError for image sizes other than the model's or a
  // category without meshes in the library.
  // With `true_hand`, the object predictors get the batch's labelled hand instead of the
  // network's own (a diagnostic: the object error without the hand's).
  std::vector<HopsPrediction> predict(const dataset::Batch& batch,
                                      const std::vector<std::string>& categories,
                                      bool true_hand = false) const;
  // One photo: `image` BGR, `object_mask` 8-bit of its size (non-zero: the object), the hand's
  // box in its pixels, a horizontal field of view `fov_deg` (5 to 150); the prediction in that
  // camera's frame (for_camera), and in `input` what the network saw. Throws InputError for
  // sizes that do not fit, a field of view out of range or a category without meshes.
  HopsPrediction predict_image(const cv::Mat& image, const cv::Mat& object_mask,
                               const cv::Rect& hand_box, double fov_deg,
                               const std::string& category,
                               dataset::NetworkInput* input = nullptr) const;
  // The voxel grid of a library mesh; throws InputError when the library lacks it.
  const geometry::VoxelGrid& voxels(const std::string& category, const std::string& id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A prediction made as if by camera `trained` re-expressed for the image's real camera `actual`
// (intrinsics of the same image): each position moves along its pixel ray to the depth that
// keeps its image size (z scaled by actual.fx / trained.fx). Orientations are kept.
HopsPrediction for_camera(const HopsPrediction& prediction, const render::Camera& trained,
                          const render::Camera& actual);

}  // namespace tograsp::nets
