#include "miner.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/symmetry.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/hands/fit.hpp"
#include "tograsp/mine/settle.hpp"

namespace tograsp::mine {

using core::InputError;
using dataset::MinedRecord;

namespace {

// The retrieved mesh's distance field: voxel and band (metres), fine enough for a fingertip.
constexpr double kFieldVoxel = 0.003, kFieldBand = 0.03;
constexpr int kSurfacePoints = 400;  // points end_agreement projects

std::array<int, 4> box_array(const cv::Rect& b) {
  return {b.x, b.y, b.width, b.height};
}

// Adds the time from construction (or the last next()) to a counter.
class Clock {
 public:
  explicit Clock(double& into) : into_(&into), start_(std::chrono::steady_clock::now()) {}
  ~Clock() { stop(); }
  void next(double& into) {
    stop();
    into_ = &into;
  }

 private:
  void stop() {
    const auto now = std::chrono::steady_clock::now();
    *into_ += std::chrono::duration<double>(now - start_).count();
    start_ = now;
  }
  double* into_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

Miner::Miner(const MineOptions& o, const objects::CategoryRegistry& reg)
    : o_(o),
      reg_(reg),
      predictor_(o.hops_model, o.library, o.retrieval_temperature),
      pre_(o.mediapipe.empty() ? open_preprocessor(o.preprocessor, reg.names())
                               : open_mediapipe_preprocessor(o.mediapipe)) {
  spdlog::info("mine: pre-processing with {}", pre_->describe());
}

std::vector<MinedRecord> Miner::run(const std::vector<dataset::ActivityImage>& images,
                                    const std::vector<cv::Mat>* pixels) {
  const auto& opt = predictor_.options();
  std::vector<MinedRecord> records;
  dataset::Batch batch;
  batch.image_size = opt.image_size, batch.crop_size = opt.crop_size;
  std::vector<std::size_t> waiting;  // records that go through HOPS
  std::vector<std::string> categories;
  std::vector<render::Camera> cameras;
  std::vector<Seen> seen;  // what the image says of each waiting record's object
  std::vector<cv::Mat> originals(images.size());  // kept for overlays
  std::vector<Detection> detections(images.size());
  for (const auto& a : images) {
    const std::size_t at = records.size();
    MinedRecord& rec = records.emplace_back();
    rec.image =
        pixels ? a.image.generic_string() : a.image.lexically_relative(o_.images).generic_string();
    rec.line = a.line, rec.task = a.task, rec.grasp_type = a.grasp_type;
    Clock clock(seconds_[kRead]);
    cv::Mat image;
    try {
      image = pixels ? (*pixels)[at] : core::read_image(a.image, cv::IMREAD_COLOR);
    } catch (const InputError& e) {
      rec.reject("unreadable", e.what());
      continue;
    }
    clock.next(seconds_[kPreprocess]);
    const Detection d = pre_->detect(image);
    clock.next(seconds_[kNetworkInput]);
    if (overlay(a)) originals[at] = image, detections[at] = d;
    if (!d.has_hand()) {
      rec.reject("no_hand", "no hand found");
      continue;
    }
    rec.hand_box = box_array(d.hand_box);
    rec.hand_score = d.hand_score;
    if (!d.has_object()) {
      rec.reject("no_object", "no object found");
      continue;
    }
    std::string category = d.category;
    if (category.empty()) {  // the pre-processor does not tell: the task must
      std::vector<std::string> with;
      for (const auto& c : reg_.all())
        if (std::find(c.tasks.begin(), c.tasks.end(), a.task) != c.tasks.end())
          with.push_back(c.name);
      if (with.size() != 1) {
        rec.reject("no_category",
                   fmt::format("the task '{}' is not one category's and the pre-processor names "
                               "none",
                               a.task));
        continue;
      }
      category = with[0];
      rec.category_from_task = true;
    }
    rec.category = category;
    rec.object_box = box_array(d.object_box);
    rec.object_score = d.object_score;
    const auto& tasks = reg_.get(category, "detected category").tasks;
    if (std::find(tasks.begin(), tasks.end(), a.task) == tasks.end()) {
      rec.reject("task_mismatch",
                 fmt::format("the detected {} has no task '{}'", category, a.task));
      continue;
    }
    const auto camera = render::Camera::with_fov(image.cols, image.rows, o_.fov_deg * M_PI / 180);
    std::optional<hands::HandFit> fit;
    if (d.landmarks) {
      if (!d.landmarks->right) {
        rec.reject("left_hand", "a left hand (the hand model is a right hand)");
        continue;
      }
      fit = hands::fit_hand(predictor_.hand(), *d.landmarks, camera);
      rec.hand_fit =
          dataset::MinedHandFit{fit->keypoint_error_m, fit->reprojection_px, fit->landmark_scale};
    }
    const auto n = dataset::network_input(image, d.object_mask, d.hand_box, camera, opt.image_size,
                                          opt.crop_size);
    dataset::append_images(batch, n.x, n.hand_crop, n.object_only, n.object_crop, n.hand_box,
                           n.object_box);
    if (fit) append_hand(batch, *fit, n.camera);
    ++batch.size;
    waiting.push_back(at);
    categories.push_back(category);
    cameras.push_back(n.camera);
    seen.push_back({camera, d.object_mask, d.tip, fit});
  }
  if (!waiting.empty()) settle(records, batch, waiting, categories, cameras, seen);
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (!overlay(images[i])) continue;
    const MinedRecord& r = records[i];
    const geometry::Mesh* m = r.T_object_hand ? &mesh(r.category, r.mesh_id).mesh : nullptr;
    draw_overlay(o_, images[i], originals[i], detections[i], r, m, predictor_.hand());
  }
  return records;
}

void Miner::log_timings(int images) const {
  const double n = std::max(1, images) / 1000.0;
  spdlog::info(
      "mine: per image {:.2f} ms reading, {:.2f} ms pre-processing, {:.2f} ms network input, "
      "{:.2f} ms HOPS, {:.2f} ms object frame, depth and g",
      seconds_[kRead] / n, seconds_[kPreprocess] / n, seconds_[kNetworkInput] / n,
      seconds_[kHops] / n, seconds_[kGrasp] / n);
}

bool Miner::overlay(const dataset::ActivityImage& a) const {
  return o_.overlay_every > 0 && (a.line - 1) % o_.overlay_every == 0;
}

// The batch's hand labels, which HOPS's object branch reads in place of its own hand
// (HopsPredictor::predict's true_hand): the fitted hand moved into the camera HOPS was
// trained with (its pixel kept). Only the MediaPipe path fills them, for every sample.
void Miner::append_hand(dataset::Batch& b, const hands::HandFit& fit,
                        const render::Camera& input_camera) const {
  nets::HopsPrediction h;
  h.T_camera_hand = h.T_camera_hand_refined = h.T_camera_object = fit.T_camera_hand;
  h = nets::for_camera(h, input_camera, predictor_.camera());
  const Eigen::Vector3d p = h.T_camera_hand.translation();
  const Eigen::Matrix3d w = h.T_camera_hand.linear();
  for (int r = 0; r < 3; ++r) b.p_hand.push_back(static_cast<float>(p(r)));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) b.w_hand.push_back(static_cast<float>(w(r, c)));
  for (int j = 0; j < hand::kJoints; ++j) b.beta.push_back(static_cast<float>(fit.beta(j)));
  for (const auto& q : hand::posed_keypoints(predictor_.hand(), h.T_camera_hand, fit.beta))
    for (int c = 0; c < 3; ++c) b.keypoints.push_back(static_cast<float>(q(c)));
  b.p_object.insert(b.p_object.end(), 3, 0.f);  // unread: the object is what HOPS predicts
  b.w_object.insert(b.w_object.end(), 9, 0.f);
}

// HOPS over the batch, then g for each record that reached it.
void Miner::settle(std::vector<MinedRecord>& records, const dataset::Batch& batch,
                   const std::vector<std::size_t>& waiting,
                   const std::vector<std::string>& categories,
                   const std::vector<render::Camera>& cameras, const std::vector<Seen>& seen) {
  Clock clock(seconds_[kHops]);
  const bool given_hand = !o_.mediapipe.empty();
  const auto predictions = predictor_.predict(batch, categories, given_hand);
  clock.next(seconds_[kGrasp]);
  for (std::size_t i = 0; i < waiting.size(); ++i) {
    MinedRecord& rec = records[waiting[i]];
    nets::HopsPrediction p = nets::for_camera(predictions[i], predictor_.camera(), cameras[i]);
    if (seen[i].fit) {  // the grasp is made of the real-image hand, not HOPS's
      p.T_camera_hand_refined = seen[i].fit->T_camera_hand;
      p.beta_refined = seen[i].fit->beta;
    }
    rec.mesh_id = p.mesh_id;
    rec.probability = p.probability;
    rec.T_camera_object_hops = p.T_camera_object;
    rec.T_camera_hand = p.T_camera_hand_refined;
    if (p.probability < o_.min_probability) {
      rec.reject("low_probability", fmt::format("retrieval probability {:.2f} below {:.2f}",
                                                p.probability, o_.min_probability));
      continue;
    }
    const KnownMesh& m = mesh(p.category, p.mesh_id);
    geometry::Pose T_co = p.T_camera_object, T_ch = p.T_camera_hand_refined;
    const double range = o_.contact_depth ? kDepthRange : 0;
    const auto& symmetry = reg_.get(p.category).symmetry;
    const bool by_image = o_.image_ends.count(p.category) && !seen[i].tip.empty();
    const bool turn = by_image || o_.turn_ends.count(p.category);
    std::vector<Eigen::Matrix3d> turns = {Eigen::Matrix3d::Identity()};
    if (turn) turns = geometry::end_turns(symmetry);
    // The image keeps the prediction or turns it; the hand chooses among the turns it allows.
    int first = 0;
    if (by_image) {
      const auto agree = end_agreement(m.surface, geometry::main_axis(symmetry), T_co, turns,
                                       seen[i].camera, seen[i].object_mask, seen[i].tip);
      double flipped = -1;
      for (std::size_t k = 1; k < agree.size(); ++k)
        if (std::isfinite(agree[k])) flipped = std::max(flipped, agree[k]);
      const bool flip = !std::isfinite(agree[0]) ? flipped >= 0 : flipped > agree[0];
      if (flip)
        first = 1, turns.erase(turns.begin());
      else
        turns.resize(1);
      rec.end_agreement = agree;
    }
    const Settled st = settle_ends(predictor_.hand(), p.beta_refined, T_ch, T_co, m.field, turns,
                                   range, by_image ? 0.0 : kEndMargin);
    T_co = st.T_camera_object, T_ch = st.T_camera_hand;
    if (o_.contact_depth) rec.hand_depth_scale = st.scale;
    if (turn) {
      rec.end_turn = first + st.turn, rec.end_costs = st.costs;
      rec.end_cue = by_image ? "image" : "contact";
    }
    rec.T_camera_object = T_co;
    rec.T_camera_hand_settled = T_ch;
    const geometry::Pose T = object_frame(T_co, T_ch);
    const grasp::SurfaceGrasp g = grasp::surface_grasp(predictor_.hand(), m.mesh, T);
    rec.T_object_hand = T;
    rec.beta = p.beta_refined;
    rec.grasp = g;
    if (m.mesh.has_parts()) {  // the part of the retrieved mesh the grasp holds
      std::size_t face = 0;
      geometry::nearest_surface_point(m.mesh, g.point, &face);
      const auto& parts = reg_.get(p.category).parts;
      const int part = m.mesh.face_parts[face];
      if (part >= 0 && part < static_cast<int>(parts.size())) rec.part = parts[part];
    }
    if (std::abs(g.offset) > o_.max_offset) {
      rec.reject("far_from_object",
                 fmt::format("palm centre {:.0f} mm from the retrieved mesh (at most {:.0f})",
                             std::abs(g.offset) * 1000, o_.max_offset * 1000));
      continue;
    }
    rec.mined = true;
    // Detection and retrieval agree: the product of their probabilities.
    rec.confidence = p.probability * *rec.hand_score * *rec.object_score;
  }
}

const KnownMesh& Miner::mesh(const std::string& category, const std::string& id) {
  const std::string key = category + "/" + id;
  auto it = meshes_.find(key);
  if (it == meshes_.end()) {
    const auto& lib = predictor_.library();
    for (const auto& e : lib.entries(category)) {
      if (e.id != id) continue;
      auto mesh = lib.load(e).mesh;
      geometry::DistanceField field(mesh, kFieldVoxel, kFieldBand);
      core::Rng rng(core::stable_hash(key));
      auto surface = geometry::sample_surface(mesh, kSurfacePoints, rng).points;
      it = meshes_.emplace(key, KnownMesh{std::move(mesh), std::move(field), std::move(surface)})
               .first;
    }
    if (it == meshes_.end())
      throw InputError(lib.dir().string(), "mesh " + key, "a mesh of the library");
  }
  return it->second;
}

}  // namespace tograsp::mine
