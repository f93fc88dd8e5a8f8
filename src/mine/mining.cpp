#include "tograsp/mine/mining.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parts.hpp"
#include "tograsp/core/progress.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/activity.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/grasp/representation.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/hands/fit.hpp"
#include "tograsp/mine/distribution.hpp"
#include "tograsp/mine/preprocess.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;
using core::InputError;
using nlohmann::json;

namespace {

constexpr int kMineFormat = 2;

std::string chunk_file(int k) {
  return fmt::format("{:05d}.jsonl", k);
}

json box_json(const cv::Rect& b) {
  return {b.x, b.y, b.width, b.height};
}

// What identifies a run: same inputs and options, same output, so that chunks of different
// runs never mix.
json run_description(const MineOptions& o) {
  const std::string ckpt = (o.hops_model / "last.pt.json").string();
  return {
      {"format", kMineFormat},
      {"images", fs::absolute(o.images).lexically_normal().string()},
      {"labels", fs::absolute(o.labels).lexically_normal().string()},
      {"labels_hash", fmt::format("{:016x}", core::stable_hash(core::read_file(o.labels)))},
      {"hops_model", fs::absolute(o.hops_model).lexically_normal().string()},
      {"hops_checkpoint_hash",
       fs::exists(ckpt) ? fmt::format("{:016x}", core::stable_hash(core::read_file(ckpt)))
                        : std::string()},
      {"preprocessor", fs::absolute(o.preprocessor).lexically_normal().string()},
      {"mediapipe",
       o.mediapipe.empty() ? std::string() : fs::absolute(o.mediapipe).lexically_normal().string()},
      {"library", fs::absolute(o.library).lexically_normal().string()},
      {"fov_deg", o.fov_deg},
      {"min_probability", o.min_probability},
      {"max_offset", o.max_offset},
      {"contact_depth", o.contact_depth},
      {"turn_ends", o.turn_ends},
      {"image_ends", o.image_ends},
      {"chunk", o.chunk}};
}

class Miner {
 public:
  Miner(const MineOptions& o, const objects::CategoryRegistry& reg)
      : o_(o),
        reg_(reg),
        predictor_(o.hops_model, o.library, o.retrieval_temperature),
        pre_(o.mediapipe.empty() ? open_preprocessor(o.preprocessor, reg.names())
                                 : open_mediapipe_preprocessor(o.mediapipe)) {
    spdlog::info("mine: pre-processing with {}", pre_->describe());
  }

  // The records of one chunk, one per image, in order.
  // `pixels`: the images themselves, instead of reading them (one per image).
  std::vector<json> run(const std::vector<dataset::ActivityImage>& images,
                        const std::vector<cv::Mat>* pixels = nullptr) {
    const auto& opt = predictor_.options();
    std::vector<json> records;
    dataset::Batch batch;
    batch.image_size = opt.image_size, batch.crop_size = opt.crop_size;
    std::vector<std::size_t> waiting;  // records that go through HOPS
    std::vector<std::string> categories;
    std::vector<render::Camera> cameras;
    std::vector<Seen> seen;  // what the image says of each waiting record's object
    std::vector<cv::Mat> originals(images.size());  // kept for overlays
    std::vector<Detection> detections(images.size());
    for (const auto& a : images) {
      json r = {{"image", pixels ? a.image.generic_string()
                                 : a.image.lexically_relative(o_.images).generic_string()},
                {"line", a.line},
                {"task", a.task},
                {"grasp_type", a.grasp_type}};
      const std::size_t at = records.size();
      records.push_back(std::move(r));
      json& rec = records.back();
      Clock clock(seconds_[0]);
      cv::Mat image;
      try {
        image = pixels ? (*pixels)[at] : core::read_image(a.image, cv::IMREAD_COLOR);
      } catch (const InputError& e) {
        reject(rec, "unreadable", e.what());
        continue;
      }
      clock.next(seconds_[1]);
      const Detection d = pre_->detect(image);
      clock.next(seconds_[2]);
      if (overlay(a)) originals[at] = image, detections[at] = d;
      if (!d.has_hand()) {
        reject(rec, "no_hand", "no hand found");
        continue;
      }
      rec["hand_box"] = box_json(d.hand_box);
      rec["hand_score"] = d.hand_score;
      if (!d.has_object()) {
        reject(rec, "no_object", "no object found");
        continue;
      }
      std::string category = d.category;
      if (category.empty()) {  // the pre-processor does not tell: the task must
        std::vector<std::string> with;
        for (const auto& c : reg_.all())
          if (std::find(c.tasks.begin(), c.tasks.end(), a.task) != c.tasks.end())
            with.push_back(c.name);
        if (with.size() != 1) {
          reject(rec, "no_category",
                 fmt::format("the task '{}' is not one category's and the pre-processor names none",
                             a.task));
          continue;
        }
        category = with[0];
        rec["category_from"] = "task";
      }
      rec["category"] = category;
      rec["object_box"] = box_json(d.object_box);
      rec["object_score"] = d.object_score;
      const auto& tasks = reg_.get(category, "detected category").tasks;
      if (std::find(tasks.begin(), tasks.end(), a.task) == tasks.end()) {
        reject(rec, "task_mismatch",
               fmt::format("the detected {} has no task '{}'", category, a.task));
        continue;
      }
      const auto camera = render::Camera::with_fov(image.cols, image.rows, o_.fov_deg * M_PI / 180);
      std::optional<hands::HandFit> fit;
      if (d.landmarks) {
        if (!d.landmarks->right) {
          reject(rec, "left_hand", "a left hand (the hand model is a right hand)");
          continue;
        }
        fit = hands::fit_hand(predictor_.hand(), *d.landmarks, camera);
        rec["hand_fit"] = {{"keypoint_error_m", fit->keypoint_error_m},
                           {"reprojection_px", fit->reprojection_px},
                           {"landmark_scale", fit->landmark_scale}};
      }
      const auto n = dataset::network_input(image, d.object_mask, d.hand_box, camera,
                                            opt.image_size, opt.crop_size);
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
    for (std::size_t i = 0; i < images.size(); ++i)
      if (overlay(images[i])) draw(images[i], originals[i], detections[i], records[i]);
    return records;
  }

  // Seconds spent reading, pre-processing, making network inputs, in HOPS, then on g.
  void log_timings(int images) const {
    const double n = std::max(1, images) / 1000.0;
    spdlog::info(
        "mine: per image {:.2f} ms reading, {:.2f} ms pre-processing, {:.2f} ms network input, "
        "{:.2f} ms HOPS, {:.2f} ms object frame, depth and g",
        seconds_[0] / n, seconds_[1] / n, seconds_[2] / n, seconds_[3] / n, seconds_[4] / n);
  }

 private:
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

  bool overlay(const dataset::ActivityImage& a) const {
    return o_.overlay_every > 0 && (a.line - 1) % o_.overlay_every == 0;
  }

  struct Seen {
    render::Camera camera;  // the image's
    cv::Mat object_mask, tip;
    std::optional<hands::HandFit> fit;  // our hand fitted to MediaPipe's (image camera)
  };

  // The batch's hand labels, which HOPS's object branch reads in place of its own hand
  // (HopsPredictor::predict's true_hand): the fitted hand moved into the camera HOPS was
  // trained with (its pixel kept). Only the MediaPipe path fills them, for every sample.
  void append_hand(dataset::Batch& b, const hands::HandFit& fit,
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
  void settle(std::vector<json>& records, const dataset::Batch& batch,
              const std::vector<std::size_t>& waiting, const std::vector<std::string>& categories,
              const std::vector<render::Camera>& cameras, const std::vector<Seen>& seen) {
    Clock clock(seconds_[3]);
    const bool given_hand = !o_.mediapipe.empty();
    const auto predictions = predictor_.predict(batch, categories, given_hand);
    clock.next(seconds_[4]);
    for (std::size_t i = 0; i < waiting.size(); ++i) {
      json& rec = records[waiting[i]];
      nets::HopsPrediction p = nets::for_camera(predictions[i], predictor_.camera(), cameras[i]);
      if (seen[i].fit) {  // the grasp is made of the real-image hand, not HOPS's
        p.T_camera_hand_refined = seen[i].fit->T_camera_hand;
        p.beta_refined = seen[i].fit->beta;
      }
      rec["mesh_id"] = p.mesh_id;
      rec["probability"] = p.probability;
      rec["T_camera_object_hops"] = geometry::pose_to_json(p.T_camera_object);
      rec["T_camera_hand"] = geometry::pose_to_json(p.T_camera_hand_refined);
      if (p.probability < o_.min_probability) {
        reject(rec, "low_probability",
               fmt::format("retrieval probability {:.2f} below {:.2f}", p.probability,
                           o_.min_probability));
        continue;
      }
      const Known& m = mesh(p.category, p.mesh_id);
      geometry::Pose T_co = p.T_camera_object, T_ch = p.T_camera_hand_refined;
      const double range = o_.contact_depth ? 0.3 : 0;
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
        rec["end_agreement"] = json::array();
        for (double a : agree) rec["end_agreement"].push_back(std::isfinite(a) ? json(a) : json());
      }
      const Settled st = settle_ends(predictor_.hand(), p.beta_refined, T_ch, T_co, m.field, turns,
                                     range, by_image ? 0.0 : 0.002);
      T_co = st.T_camera_object, T_ch = st.T_camera_hand;
      if (o_.contact_depth) rec["hand_depth_scale"] = st.scale;
      if (turn) {
        rec["end_turn"] = first + st.turn, rec["end_costs"] = st.costs;
        rec["end_cue"] = by_image ? "image" : "contact";
      }
      rec["T_camera_object"] = geometry::pose_to_json(T_co);
      rec["T_camera_hand_settled"] = geometry::pose_to_json(T_ch);
      const geometry::Pose T = object_frame(T_co, T_ch);
      const grasp::SurfaceGrasp g = grasp::surface_grasp(predictor_.hand(), m.mesh, T);
      rec["T_object_hand"] = geometry::pose_to_json(T);
      rec["beta"] =
          std::vector<double>(p.beta_refined.data(), p.beta_refined.data() + hand::kJoints);
      rec["grasp"] = grasp::to_json(g);
      if (m.mesh.has_parts()) {  // the part of the retrieved mesh the grasp holds
        std::size_t face = 0;
        geometry::nearest_surface_point(m.mesh, g.point, &face);
        const auto& parts = reg_.get(p.category).parts;
        const int part = m.mesh.face_parts[face];
        if (part >= 0 && part < static_cast<int>(parts.size())) rec["part"] = parts[part];
      }
      if (std::abs(g.offset) > o_.max_offset) {
        reject(rec, "far_from_object",
               fmt::format("palm centre {:.0f} mm from the retrieved mesh (at most {:.0f})",
                           std::abs(g.offset) * 1000, o_.max_offset * 1000));
        continue;
      }
      rec["status"] = "mined";
      // Detection and retrieval agree: the product of their probabilities.
      rec["confidence"] =
          p.probability * rec["hand_score"].get<double>() * rec["object_score"].get<double>();
    }
  }

  // The image with the masks' outlines (hand orange, object blue), the retrieved mesh at its
  // pose, the hand's keypoints (yellow) and the outcome.
  void draw(const dataset::ActivityImage& a, const cv::Mat& image, const Detection& d,
            const json& rec) {
    cv::Mat out =
        image.empty() ? cv::Mat(240, 320, CV_8UC3, cv::Scalar(255, 255, 255)) : image.clone();
    const double scale = std::max(1.0, 480.0 / std::max(out.cols, out.rows));
    cv::resize(out, out, cv::Size(), scale, scale, cv::INTER_LINEAR);
    for (const auto& [mask, colour] : {std::pair{d.hand_mask, cv::Scalar(0, 140, 255)},
                                       std::pair{d.object_mask, cv::Scalar(255, 90, 0)}}) {
      if (mask.empty()) continue;
      cv::Mat big;
      cv::resize(mask, big, out.size(), 0, 0, cv::INTER_NEAREST);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(big, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(out, contours, -1, colour, 2, cv::LINE_AA);
    }
    if (rec.contains("T_object_hand") && !image.empty()) {
      const auto camera = render::Camera::with_fov(image.cols, image.rows, o_.fov_deg * M_PI / 180);
      const auto T_co = geometry::pose_from_json(rec["T_camera_object"], "record");
      const auto T_ch = T_co * geometry::pose_from_json(rec["T_object_hand"], "record");
      render::draw_silhouette(out, camera, mesh(rec["category"], rec["mesh_id"]).mesh, T_co,
                              cv::Scalar(255, 120, 0), scale);
      render::draw_axes(out, camera, T_co, 0.05, scale);
      hand::Beta beta;
      for (int j = 0; j < hand::kJoints; ++j) beta[j] = rec["beta"][j];
      std::array<Eigen::Vector2d, hand::kKeypoints> uv;
      const auto k = hand::posed_keypoints(predictor_.hand(), T_ch, beta);
      for (int j = 0; j < hand::kKeypoints; ++j) uv[j] = camera.project(k[j]);
      render::draw_hand(out, uv, cv::Scalar(0, 255, 255), scale);
    }
    const std::string label =
        rec["status"] == "mined"
            ? fmt::format("{} {}: {} p={:.2f}", rec.value("category", ""), a.task,
                          rec.value("mesh_id", ""), rec.value("probability", 0.0))
            : a.task + ": " + rec.value("reason", "");
    cv::rectangle(out, cv::Rect(0, 0, out.cols, 24), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(out, label, {6, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
    core::write_png(o_.out / "overlays" / fmt::format("{:06d}.png", a.line), out);
  }

  static void reject(json& rec, const std::string& code, const std::string& reason) {
    rec["status"] = "rejected";
    rec["rejection"] = code;
    rec["reason"] = reason;
  }

  // A retrieved mesh with its distance field (for settle_depth), loaded once.
  struct Known {
    geometry::Mesh mesh;
    geometry::DistanceField field;
    std::vector<Eigen::Vector3d> surface;  // for end_agreement
  };
  const Known& mesh(const std::string& category, const std::string& id) {
    const std::string key = category + "/" + id;
    auto it = meshes_.find(key);
    if (it == meshes_.end()) {
      const auto& lib = predictor_.library();
      for (const auto& e : lib.entries(category)) {
        if (e.id != id) continue;
        auto mesh = lib.load(e).mesh;
        geometry::DistanceField field(mesh, 0.003, 0.03);
        core::Rng rng(core::stable_hash(key));
        auto surface = geometry::sample_surface(mesh, 400, rng).points;
        it = meshes_.emplace(key, Known{std::move(mesh), std::move(field), std::move(surface)})
                 .first;
      }
      if (it == meshes_.end())
        throw InputError(lib.dir().string(), "mesh " + key, "a mesh of the library");
    }
    return it->second;
  }

  const MineOptions& o_;
  const objects::CategoryRegistry& reg_;
  nets::HopsPredictor predictor_;
  std::unique_ptr<Preprocessor> pre_;
  std::map<std::string, Known> meshes_;
  double seconds_[5] = {0, 0, 0, 0, 0};
};

// The outputs from every chunk's records, in image order.
MineStats write_outputs(const MineOptions& o, const std::vector<json>& records,
                        const objects::CategoryRegistry& reg) {
  MineStats s;
  std::map<std::pair<std::string, std::string>, std::vector<const json*>> mined;
  std::map<std::string, int> rejections;
  std::string rejected;
  for (const auto& r : records) {
    if (r.at("status") == "mined") {
      mined[{r.at("category").get<std::string>(), r.at("task").get<std::string>()}].push_back(&r);
      ++s.mined;
    } else {
      ++rejections[r.at("rejection").get<std::string>()];
      rejected += r.dump() + "\n";
      ++s.rejected;
    }
  }
  // Every (category, task) gets its file, empty when nothing was mined for it.
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      std::string lines;
      for (const json* r : mined[{c.name, t}]) lines += r->dump() + "\n";
      core::make_directories(o.out / "grasps" / c.name);
      core::write_file_atomic(o.out / "grasps" / c.name / (t + ".jsonl"), lines);
    }
  }
  core::write_file_atomic(o.out / "rejected.jsonl", rejected);
  std::string md = fmt::format(
      "# Mined grasps\n\n{} labelled images from `{}`: {} mined, {} rejected.\n\n"
      "| category | task | mined | mean retrieval probability | mean confidence | mean "
      "|s| (mm) | picture |\n|---|---|---|---|---|---|---|\n",
      records.size(), o.labels.string(), s.mined, s.rejected);
  const auto pictures = write_distributions(o.out / "distribution", mined, o.library, reg);
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      const auto& list = mined[{c.name, t}];
      double p = 0, conf = 0, off = 0;
      for (const json* r : list) {
        p += r->at("probability").get<double>();
        conf += r->at("confidence").get<double>();
        off += std::abs(r->at("grasp").at("offset").get<double>()) * 1000;
      }
      const double n = std::max<double>(1, list.size());
      const auto pic = pictures.find({c.name, t});
      md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {:.1f} | {} |\n", c.name, t,
                        list.size(), p / n, conf / n, off / n,
                        pic == pictures.end() ? "" : fmt::format("![]({})", pic->second));
    }
  }
  md += "\n| rejection | images |\n|---|---|\n";
  for (const auto& [code, count] : rejections) md += fmt::format("| {} | {} |\n", code, count);
  if (fs::is_directory(o.out / "overlays")) {
    // A sheet of the first overlays, in label order.
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(o.out / "overlays"))
      if (f.path().extension() == ".png") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    std::vector<cv::Mat> tiles;
    for (std::size_t i = 0; i < files.size() && tiles.size() < 16; ++i) {
      cv::Mat m = cv::imread(files[i].string(), cv::IMREAD_COLOR), small;
      if (m.empty()) continue;
      cv::resize(m, small, cv::Size(240, 240), 0, 0, cv::INTER_AREA);
      tiles.push_back(small);
    }
    if (!tiles.empty()) {
      core::write_png(o.out / "overlays.png", core::tile_grid(tiles, 4));
      md +=
          "\nOverlays (masks: hand orange, object blue; retrieved mesh; hand yellow):\n\n"
          "![overlays](overlays.png)\n";
    }
  }
  core::write_file_atomic(o.out / "summary.md", md);
  s.complete = true;
  return s;
}

}  // namespace

geometry::Pose object_frame(const geometry::Pose& T_camera_object,
                            const geometry::Pose& T_camera_hand) {
  return T_camera_object.inverse() * T_camera_hand;
}

geometry::Pose settle_depth(const hand::HandModel& hand, const hand::Beta& beta,
                            const geometry::Pose& T_camera_hand,
                            const geometry::Pose& T_camera_object,
                            const geometry::DistanceField& field, double range, double* scale,
                            double* cost_out) {
  const auto pads = hand.pose(beta).pads;
  const geometry::Pose T_object_camera = T_camera_object.inverse();
  auto cost = [&](double f) {
    geometry::Pose T = T_camera_hand;
    T.translation() *= f;
    double c = 0;
    for (const auto& pad : pads)
      c += std::min(std::abs(field.distance(T_object_camera * (T * pad.point))), 0.015);
    return c;
  };
  // Ties (all pads beyond the cap) keep the factor nearest 1.
  double best = 1, best_cost = cost(1);
  const int steps = static_cast<int>(std::round(range / 0.01));
  for (int k = -steps; k <= steps; ++k) {
    const double f = 1 + 0.01 * k, c = cost(f);
    if (c < best_cost - 1e-12 ||
        (std::abs(c - best_cost) <= 1e-12 && std::abs(f - 1) < std::abs(best - 1)))
      best = f, best_cost = c;
  }
  if (scale) *scale = best;
  if (cost_out) *cost_out = best_cost;
  geometry::Pose T = T_camera_hand;
  T.translation() *= best;
  return T;
}

Settled settle_ends(const hand::HandModel& hand, const hand::Beta& beta,
                    const geometry::Pose& T_camera_hand, const geometry::Pose& T_camera_object,
                    const geometry::DistanceField& field, const std::vector<Eigen::Matrix3d>& turns,
                    double range, double margin) {
  Settled best;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    geometry::Pose T_co = T_camera_object;
    T_co.linear() = T_camera_object.linear() * turns[k];
    double scale = 1, cost = 0;
    const geometry::Pose T_ch =
        settle_depth(hand, beta, T_camera_hand, T_co, field, range, &scale, &cost);
    best.costs.push_back(cost);
    if (k == 0 || cost < best.costs[best.turn] - margin) {
      best.T_camera_object = T_co, best.T_camera_hand = T_ch;
      best.scale = scale, best.turn = static_cast<int>(k);
    }
  }
  return best;
}

std::vector<double> end_agreement(const std::vector<Eigen::Vector3d>& surface, int main_axis,
                                  const geometry::Pose& T_camera_object,
                                  const std::vector<Eigen::Matrix3d>& turns,
                                  const render::Camera& camera, const cv::Mat& object_mask,
                                  const cv::Mat& tip) {
  if (object_mask.size() != tip.size() || object_mask.type() != CV_8U || tip.type() != CV_32F)
    throw InputError("end_agreement", "object_mask, tip",
                     "a CV_8U mask and a CV_32F map of one size");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& q : surface) lo = std::min(lo, q[main_axis]), hi = std::max(hi, q[main_axis]);
  const double mid = (lo + hi) / 2;
  std::vector<double> out;
  for (const auto& turn : turns) {
    geometry::Pose T = T_camera_object;
    T.linear() = T_camera_object.linear() * turn;
    double sum = 0;
    int n = 0;
    for (const auto& q : surface) {
      const Eigen::Vector2d uv = camera.project(T * q);
      if (!uv.allFinite() || uv.x() < 0 || uv.y() < 0 || uv.x() >= tip.cols || uv.y() >= tip.rows)
        continue;
      const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
      if (!object_mask.at<uchar>(v, u)) continue;
      const double t = tip.at<float>(v, u);
      sum += q[main_axis] > mid ? t : 1 - t;
      ++n;
    }
    out.push_back(n >= 10 ? sum / n : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

void use_models(MineOptions& o, const fs::path& models, const std::string& hand,
                const fs::path& preprocess) {
  o.hops_model = models / "hops";
  o.preprocessor = !preprocess.empty()                      ? preprocess
                   : fs::exists(models / "preprocess.yaml") ? models / "preprocess.yaml"
                                                            : models / "seg";
  if (hand == "mediapipe") {
    if (!preprocess.empty())
      throw InputError("mine", "--preprocess",
                       "no pre-processor with --hand mediapipe (it has its own)");
    o.mediapipe = models / "mediapipe";
  } else if (hand != "hops") {
    throw InputError("mine", "--hand " + hand, "hops or mediapipe");
  }
}

struct ImageMiner::Impl {
  MineOptions options;
  objects::CategoryRegistry categories;
  Miner miner{options, categories};
};

ImageMiner::ImageMiner(const MineOptions& o, const objects::CategoryRegistry& reg)
    : impl_(new Impl{o, reg}) {
  impl_->options.overlay_every = 0;
}
ImageMiner::~ImageMiner() = default;

std::vector<json> ImageMiner::mine(const std::vector<cv::Mat>& images,
                                   const std::vector<std::string>& tasks,
                                   const std::vector<std::string>& names) {
  if (tasks.size() != images.size() || (!names.empty() && names.size() != images.size()))
    throw InputError("mine", "tasks",
                     fmt::format("one task (and name) per image, {} of them", images.size()));
  std::vector<dataset::ActivityImage> listed(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    bool known = false;
    for (const auto& c : impl_->categories.all())
      known = known || std::count(c.tasks.begin(), c.tasks.end(), tasks[i]);
    if (!known) throw InputError("mine", "task " + tasks[i], "a task of some category");
    listed[i].image = names.empty() ? fmt::format("image {}", i) : names[i];
    listed[i].task = tasks[i];
    listed[i].line = static_cast<int>(i) + 1;
  }
  return impl_->miner.run(listed, &images);
}

MineStats mine(const MineOptions& o, const objects::CategoryRegistry& reg) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InputError("--shard", fmt::format("{}/{}", o.shard_index, o.shard_count),
                     "i/N, 0 <= i < N");
  if (o.chunk < 1) throw InputError("--chunk", std::to_string(o.chunk), "at least 1");
  if (!(o.fov_deg > 5 && o.fov_deg < 150))
    throw InputError("--fov", std::to_string(o.fov_deg), "5 to 150 degrees");
  if (!(o.min_probability >= 0 && o.min_probability <= 1))
    throw InputError("--min-probability", std::to_string(o.min_probability), "0 to 1");
  if (!(o.max_offset > 0)) throw InputError("--max-offset", std::to_string(o.max_offset), "> 0");
  std::set<std::string> tasks;
  for (const auto& c : reg.all()) tasks.insert(c.tasks.begin(), c.tasks.end());
  const auto images = dataset::read_activity_labels(o.images, o.labels, tasks);
  if (!fs::exists(o.hops_model / "last.pt"))
    throw InputError((o.hops_model / "last.pt").string(), "", "a HOPS checkpoint");

  const json description = run_description(o);
  const fs::path chunks = o.out / "chunks", run_file = o.out / "mine.json";
  if (fs::exists(run_file)) {
    json old;
    try {
      old = json::parse(core::read_file(run_file));
    } catch (const json::exception&) {
      throw InputError(run_file.string(), "", "a mining run description");
    }
    if (old != description)
      throw InputError(run_file.string(), "",
                       "the same inputs and options as this run (use another --out)");
  }
  MineStats s;
  s.images = static_cast<int>(images.size());
  s.chunks = (s.images + o.chunk - 1) / o.chunk;
  std::vector<int> todo;
  std::vector<std::string> all, own, files, logs;  // of the shard's completion record
  for (int k = 0; k < s.chunks; ++k) all.push_back(chunk_file(k));
  for (int k = o.shard_index; k < s.chunks; k += o.shard_count) {
    own.push_back(all[k]);
    files.push_back("chunks/" + all[k]);
    for (int i = k * o.chunk; i < std::min(s.images, (k + 1) * o.chunk); ++i)
      logs.push_back(fmt::format("overlays/{:06d}.png", images[i].line));
    if (fs::exists(chunks / chunk_file(k))) {
      if (!o.resume)
        throw InputError(o.out.string(), "chunks/" + chunk_file(k),
                         "no earlier output (use --resume)");
      ++s.chunks_skipped;
      continue;
    }
    todo.push_back(k);
  }
  core::make_directories(chunks);
  if (o.overlay_every > 0) core::make_directories(o.out / "overlays");
  core::write_file_atomic(run_file, description.dump(1) + "\n");
  if (!todo.empty()) {
    Miner miner(o, reg);
    std::size_t total = 0;
    for (const int k : todo) total += std::min(o.chunk, s.images - k * o.chunk);
    core::Progress progress("mine", total);
    for (const int k : todo) {
      const auto first = images.begin() + static_cast<std::ptrdiff_t>(k) * o.chunk;
      const auto last = images.begin() + std::min<std::ptrdiff_t>(s.images, (k + 1LL) * o.chunk);
      std::string lines;
      for (const auto& r : miner.run({first, last})) lines += r.dump() + "\n";
      core::write_file_atomic(chunks / chunk_file(k), lines);
      ++s.chunks_written;
      progress.tick(static_cast<std::size_t>(last - first));
    }
    miner.log_timings(static_cast<int>(total));
  }
  core::write_part(o.out, "mine", o.shard_index, o.shard_count, description, all, own, files,
                   {"mine.json"}, logs);
  for (int k = 0; k < s.chunks; ++k) {
    if (!fs::exists(chunks / chunk_file(k))) {
      spdlog::info("mine: shard {}/{} done; chunk {} of {} is still missing, outputs wait for it",
                   o.shard_index, o.shard_count, k, s.chunks);
      return s;
    }
  }
  const MineStats out = finish(o.out, s.chunks, reg);
  s.mined = out.mined, s.rejected = out.rejected, s.complete = true;
  return s;
}

MineStats finish(const fs::path& out, int chunks, const objects::CategoryRegistry& reg) {
  const fs::path run_file = out / "mine.json";
  MineOptions o;
  o.out = out;
  try {
    const json d = json::parse(core::read_file(run_file));
    o.labels = d.at("labels").get<std::string>();
    o.library = d.at("library").get<std::string>();
  } catch (const json::exception&) {
    throw InputError(run_file.string(), "",
                     "a mining run description of format " + std::to_string(kMineFormat));
  }
  std::vector<json> records;
  for (int k = 0; k < chunks; ++k)
    for (auto& r : core::read_jsonl(out / "chunks" / chunk_file(k)))
      records.push_back(std::move(r));
  return write_outputs(o, records, reg);
}

}  // namespace tograsp::mine
