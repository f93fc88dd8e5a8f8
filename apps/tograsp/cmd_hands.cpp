// tograsp hands: real-image hand detection (MediaPipe Hands' models through our TFLite loader).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/dataset/writer.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/hands/detect.hpp"
#include "tograsp/hands/fit.hpp"
#include "tograsp/hands/object.hpp"
#include "tograsp/mine/preprocess.hpp"
#include "tograsp/render/overlay.hpp"
#include "tograsp/robot/view.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

nlohmann::json to_json(const hands::Hand& h) {
  auto points = [](const auto& ps) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : ps) a.push_back({p.x(), p.y(), p.z()});
    return a;
  };
  nlohmann::json keypoints = nlohmann::json::array();
  for (const auto& k : h.palm.keypoints) keypoints.push_back({k.x(), k.y()});
  return {{"presence", h.presence},
          {"hand", h.right ? "right" : "left"},
          {"handedness", h.handedness},
          {"palm",
           {{"score", h.palm.score},
            {"center", {h.palm.center.x(), h.palm.center.y()}},
            {"size", {h.palm.size.x(), h.palm.size.y()}},
            {"keypoints", keypoints}}},
          {"crop",
           {{"center", {h.crop.center.x(), h.crop.center.y()}},
            {"size", {h.crop.size.x(), h.crop.size.y()}},
            {"rotation_rad", h.crop.rotation}}},
          {"landmarks_px", points(h.landmarks)},
          {"world_m", points(h.world)}};
}

nlohmann::json to_json(const hands::HandFit& f) {
  nlohmann::json pose = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) pose.push_back(f.T_camera_hand.matrix()(r, c));
  return {{"T_camera_hand", pose},
          {"p_hand_m",
           {f.T_camera_hand.translation().x(), f.T_camera_hand.translation().y(),
            f.T_camera_hand.translation().z()}},
          {"beta_rad", std::vector<double>(f.beta.data(), f.beta.data() + f.beta.size())},
          {"landmark_scale", f.landmark_scale},
          {"mirrored", f.mirrored},
          {"keypoint_error_m", f.keypoint_error_m},
          {"reprojection_px", f.reprojection_px}};
}

// beta from a sample record.
hand::Beta record_beta(const nlohmann::json& r) {
  hand::Beta beta;
  for (int i = 0; i < hand::kJoints; ++i) beta(i) = r.at("beta").at(i).get<double>();
  return beta;
}

// The labelled photos (tests/data/photos-ho3d.json's format): per image the hand box and the
// object's polygons, drawn into a mask of the image's size.
struct LabelledPhoto {
  std::string name, object, category;
  cv::Rect hand_box;
  std::vector<std::vector<cv::Point>> polygons;
};

std::vector<LabelledPhoto> read_labels(const fs::path& file) {
  const auto j =
      nlohmann::json::parse(core::read_file(file, core::kMaxConfigBytes), nullptr, false);
  if (j.is_discarded() || !j.contains("images") || !j["images"].is_object())
    throw InputError(file.string(), "images", "a JSON object of labelled images");
  std::vector<LabelledPhoto> out;
  for (const auto& [name, a] : j["images"].items()) {
    try {
      LabelledPhoto p{name, a.at("object"), a.at("category"), {}, {}};
      const auto b = a.at("hand_box").get<std::vector<int>>();
      if (b.size() != 4 || b[2] <= b[0] || b[3] <= b[1]) throw std::runtime_error("hand_box");
      p.hand_box = cv::Rect(cv::Point(b[0], b[1]), cv::Point(b[2], b[3]));
      for (const auto& poly : a.at("polygons")) {
        std::vector<cv::Point> pts;
        for (const auto& xy : poly) pts.emplace_back(xy.at(0).get<int>(), xy.at(1).get<int>());
        if (pts.size() < 3) throw std::runtime_error("polygons");
        p.polygons.push_back(pts);
      }
      out.push_back(p);
    } catch (const std::exception&) {
      throw InputError(file.string(), "images." + name,
                       "object, category, hand_box [x0, y0, x1, y1] and polygons of [x, y] points");
    }
  }
  return out;
}

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0;
}

}  // namespace

void add_hands_commands(CLI::App& app, Context& ctx) {
  static std::vector<std::string> images;
  static std::string out, models;
  static hands::DetectorOptions o;
  static bool lite = false;
  static double fov_deg = 0;
  static std::string intrinsics;
  static std::string data, split = "val", eval_out, photos, photo_labels;
  static int limit = 0;
  // The real-photo mode of `hands eval`: the hand against its box, the held object's mask
  // against its polygons.
  static const auto eval_photos = [&ctx](const CLI::App& cmd) {
    if (photo_labels.empty()) throw InputError("hands eval", "--labels", "the photos' labels");
    const auto labelled = read_labels(photo_labels);
    const hands::Detector detector(fs::path(models) / "mediapipe", o);
    // The segmentation network of the release models, for comparison, when it is there.
    const fs::path seg_dir = fs::path(models) / "seg";
    const auto seg = fs::exists(seg_dir / "seg.pt")
                         ? mine::open_preprocessor(seg_dir, ctx.categories().names())
                         : nullptr;
    std::string md = fmt::format(
        "MediaPipe Hands ({}) and the held object's mask grown from the hand, on `{}` against "
        "`{}`; the last column is the object mask of the segmentation network (`{}`) for "
        "comparison.\n\n| image | object | hand found | landmarks in the hand box | object mask "
        "IoU | segmentation's IoU |\n|---|---|---|---|---|---|\n",
        lite ? "lite" : "full", photos, photo_labels, seg ? seg_dir.string() : "absent");
    double seg_sum = 0, seg_bottles = 0;
    int found = 0, on_hand = 0;
    double iou_sum = 0, bottle_iou = 0;
    int bottles = 0;
    nlohmann::json rows = nlohmann::json::array();
    std::vector<cv::Mat> tiles;
    for (const auto& p : labelled) {
      const cv::Mat bgr = core::read_image(fs::path(photos) / p.name, cv::IMREAD_COLOR);
      cv::Mat truth = cv::Mat::zeros(bgr.size(), CV_8U);
      cv::fillPoly(truth, p.polygons, cv::Scalar(255));
      const auto hs = detector.detect(bgr);
      bool inside = false;
      double iou = 0;
      cv::Mat overlay = hands::draw_hands(bgr, hs);
      if (!hs.empty()) {
        Eigen::Vector2d centre = Eigen::Vector2d::Zero();
        for (const auto& l : hs[0].landmarks) centre += l.head<2>() / 21;
        inside = p.hand_box.contains(cv::Point(centre.x(), centre.y()));
        const cv::Mat mask = hands::held_object_mask(bgr, hs[0]);
        if (!mask.empty()) {
          iou = mask_iou(mask, truth);
          std::vector<std::vector<cv::Point>> contours;
          cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
          cv::drawContours(overlay, contours, -1, cv::Scalar(255, 255, 0), 2);
        }
      }
      double seg_iou = 0;
      if (seg) {
        const mine::Detection d = seg->detect(bgr);
        if (d.has_object()) seg_iou = mask_iou(d.object_mask, truth);
      }
      seg_sum += seg_iou;
      if (p.category == "bottle") seg_bottles += seg_iou;
      cv::polylines(overlay, p.polygons, true, cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
      cv::rectangle(overlay, p.hand_box, cv::Scalar(0, 255, 0), 1);
      tiles.push_back(overlay);
      found += !hs.empty(), on_hand += inside, iou_sum += iou;
      if (p.category == "bottle") bottle_iou += iou, ++bottles;
      md += fmt::format("| {} | {} ({}) | {} | {} | {:.2f} | {:.2f} |\n", p.name, p.object,
                        p.category, hs.empty() ? "no" : "yes", inside ? "yes" : "no", iou, seg_iou);
      rows.push_back(nlohmann::json{{"image", p.name},
                                    {"hand_found", !hs.empty()},
                                    {"on_hand", inside},
                                    {"object_iou", iou},
                                    {"segmentation_iou", seg_iou},
                                    {"category", p.category}});
    }
    const double n = std::max<double>(1, labelled.size());
    md += fmt::format(
        "\nHand found in {} of {} ({} with its landmarks in the labelled hand box); object mask "
        "IoU {:.2f} on average, {:.2f} on the {} bottle photos (0 where no hand was found); the "
        "segmentation network's {:.2f} and {:.2f}.\n",
        found, labelled.size(), on_hand, iou_sum / n, bottles ? bottle_iou / bottles : 0.0, bottles,
        seg_sum / n, bottles ? seg_bottles / bottles : 0.0);
    core::make_directories(eval_out);
    core::write_file_atomic(fs::path(eval_out) / "eval.md", md);
    core::write_file_atomic(fs::path(eval_out) / "eval.json",
                            nlohmann::json{{"images", rows}}.dump(1) + "\n");
    core::write_png(fs::path(eval_out) / "examples.png", core::tile_grid(tiles, 5));
    ctx.save_settings(cmd, fs::path(eval_out) / "settings.json");
    std::cout << md;
  };

  CLI::App* hands = app.add_subcommand(
      "hands", "Real-image hands: MediaPipe Hands' palm and landmark models (docs/hands.md)");
  hands->require_subcommand(1);
  auto* d = hands->add_subcommand("detect", "Palms, then 21 landmarks per hand, per image");
  d->add_option("--image", images, "Images (PNG or JPEG)")->required();
  d->add_option("--out", out,
                "Output folder: <image stem>.json and .png per image, overlays.png, hands.md")
      ->required();
  add_models_option(d, models, "mediapipe/ (scripts/install-deps.sh installs it)");
  d->add_flag("--lite", lite, "The lite models (faster, less accurate)");
  d->add_option("--max-hands", o.max_hands, "Hands kept per image")->check(CLI::Range(1, 16));
  auto* fov = d->add_option("--fov", fov_deg,
                            "Horizontal field of view (degrees): also fit our hand (pose, beta)")
                  ->check(CLI::Range(1.0, 179.0));
  d->add_option("--intrinsics", intrinsics,
                "Camera intrinsics YAML (as for grasp): also fit our hand")
      ->excludes(fov);
  d->callback([&ctx, d] {
    ctx.action = [&ctx, d] {
      o.full = !lite;
      // Every image read (and its name checked) before anything is written.
      std::set<std::string> stems;
      std::vector<cv::Mat> bgr;
      for (const auto& file : images) {
        if (!stems.insert(fs::path(file).stem().string()).second)
          throw InputError(file, "--image", "images with distinct file names (outputs by stem)");
        bgr.push_back(core::read_image(file, cv::IMREAD_COLOR));
      }
      const hands::Detector detector(fs::path(models) / "mediapipe", o);
      const robot::Intrinsics k =
          intrinsics.empty() ? robot::Intrinsics{} : robot::load_intrinsics(intrinsics);
      const hand::HandModel hand_model;
      core::make_directories(out);
      std::string md = fmt::format(
          "Hands found by MediaPipe Hands ({} models) through tograsp's TFLite loader.\n\n"
          "| image | hands | presence | hand (handedness) | palm score | ms "
          "|\n|---|---|---|---|---|---|\n",
          lite ? "lite" : "full");
      int found = 0;
      std::vector<cv::Mat> tiles;  // every overlay at the first one's size, for overlays.png
      for (std::size_t i = 0; i < images.size(); ++i) {
        const auto start = std::chrono::steady_clock::now();
        const auto hs = detector.detect(bgr[i]);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        nlohmann::json j = {{"image", images[i]},
                            {"width", bgr[i].cols},
                            {"height", bgr[i].rows},
                            {"models", lite ? "lite" : "full"},
                            {"hands", nlohmann::json::array()}};
        std::string presence, side, palm;
        cv::Mat overlay = hands::draw_hands(bgr[i], hs);
        // The camera: the intrinsics as given, or a pinhole of --fov centred on this image.
        render::Camera cam = k.camera;
        if (fov_deg > 0)
          cam = render::Camera::with_fov(bgr[i].cols, bgr[i].rows, fov_deg * M_PI / 180);
        for (const auto& h : hs) {
          j["hands"].push_back(to_json(h));
          if (cam.fx > 0) {
            const hands::HandFit f = hands::fit_hand(hand_model, h, cam);
            j["hands"].back()["fit"] = to_json(f);
            const auto k = hands::fitted_keypoints(hand_model, f);
            std::array<Eigen::Vector2d, hand::kKeypoints> uv;
            for (int j = 0; j < hand::kKeypoints; ++j) uv[j] = cam.project(k[j]);
            render::draw_hand(overlay, uv, cv::Scalar(255, 120, 0));
          }
          presence += fmt::format("{}{:.2f}", presence.empty() ? "" : ", ", h.presence);
          side += fmt::format("{}{} ({:.2f})", side.empty() ? "" : ", ", h.right ? "right" : "left",
                              h.handedness);
          palm += fmt::format("{}{:.2f}", palm.empty() ? "" : ", ", h.palm.score);
        }
        found += !hs.empty();
        const std::string stem = fs::path(images[i]).stem().string();
        core::write_file_atomic(fs::path(out) / (stem + ".json"), j.dump(1) + "\n");
        core::write_png(fs::path(out) / (stem + ".png"), overlay);
        cv::Mat tile;
        const double scale = 320.0 / bgr[0].cols;
        cv::resize(overlay, tile,
                   cv::Size(320, std::max(1, static_cast<int>(bgr[0].rows * scale))));
        cv::putText(tile, stem, cv::Point(4, tile.rows - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
        tiles.push_back(tile);
        md += fmt::format("| {} | {} | {} | {} | {} | {:.0f} |\n", stem, hs.size(),
                          hs.empty() ? "-" : presence, hs.empty() ? "-" : side,
                          hs.empty() ? "-" : palm, ms);
      }
      md += fmt::format("\nA hand in {} of {} images.\n", found, images.size());
      core::write_png(fs::path(out) / "overlays.png", core::tile_grid(tiles, 5));
      core::write_file_atomic(fs::path(out) / "hands.md", md);
      ctx.save_settings(*d, fs::path(out) / "settings.json");
      std::cout << md;
    };
  });

  auto* ev = hands->add_subcommand(
      "eval", "On a synthetic set, where the truth is known: detection, handedness, fitted hand");
  auto* data_opt = ev->add_option("--data", data, "Dataset directory (from 'synth generate')");
  auto* photos_opt = ev->add_option("--photos", photos, "Or a folder of real photos, with --labels")
                         ->excludes(data_opt);
  ev->add_option("--labels", photo_labels,
                 "The photos' labels (hand box, object polygons; tests/data/photos-ho3d.json)")
      ->needs(photos_opt);
  ev->add_option("--split", split, "Split to evaluate");
  ev->add_option("--limit", limit, "At most this many samples of the split (0: all)")
      ->check(CLI::NonNegativeNumber);
  ev->add_option("--out", eval_out, "Output folder (eval.md, eval.json, examples.png)")->required();
  add_models_option(ev, models, "mediapipe/ (scripts/install-deps.sh installs it)");
  ev->add_flag("--lite", lite, "The lite models");
  ev->callback([&ctx, ev] {
    ctx.action = [&ctx, ev] {
      o.full = !lite;
      o.max_hands = 1;
      if (data.empty() == photos.empty())
        throw InputError("hands eval", "--data, --photos", "one of them");
      if (!photos.empty()) return eval_photos(*ev);
      const hands::Detector detector(fs::path(models) / "mediapipe", o);
      const hand::HandModel hand_model;
      int samples = 0, found = 0, right = 0;
      double position_mm = 0, joints_deg = 0, reprojection = 0;
      std::vector<cv::Mat> tiles;
      for (const auto& r : dataset::read_samples(data)) {
        if (r.value("split", "") != split || !r.contains("files")) continue;
        if (limit > 0 && samples >= limit) break;
        ++samples;
        const fs::path shard = r.at("shard_dir").get<std::string>();
        const cv::Mat x =
            core::read_image(shard / r["files"]["x"].get<std::string>(), cv::IMREAD_COLOR);
        const auto hs = detector.detect(x);
        if (tiles.size() < 20) tiles.push_back(hands::draw_hands(x, hs));
        if (hs.empty()) continue;
        ++found;
        right += hs[0].right;
        const auto k = r.at("intrinsics");
        render::Camera cam;
        cam.fx = k.at(0), cam.fy = k.at(1), cam.cx = k.at(2), cam.cy = k.at(3);
        cam.width = x.cols, cam.height = x.rows;
        const hands::HandFit f = hands::fit_hand(hand_model, hs[0], cam);
        const auto p = r.at("p_H");
        const Eigen::Vector3d truth(p.at(0), p.at(1), p.at(2));
        // As hops eval measures: mean absolute coordinate error, mean absolute joint error.
        position_mm += 1000 * (f.T_camera_hand.translation() - truth).cwiseAbs().mean();
        joints_deg += 180 / M_PI * (f.beta - record_beta(r)).cwiseAbs().mean();
        reprojection += f.reprojection_px;
      }
      if (samples == 0) throw InputError(data, "--split " + split, "samples of that split");
      const double n = std::max(found, 1);
      const nlohmann::json j = {{"data", data},
                                {"split", split},
                                {"samples", samples},
                                {"detected", found},
                                {"right_hand", right},
                                {"position_mae_mm", position_mm / n},
                                {"joint_mae_deg", joints_deg / n},
                                {"reprojection_px", reprojection / n}};
      const std::string md = fmt::format(
          "MediaPipe Hands ({}) on `{}`, split `{}` ({} images): hand found in {} ({:.1f} %), "
          "called right (all are) in {} of those.\n\n"
          "| fitted hand (found images) | value |\n|---|---|\n"
          "| position MAE (mm, per coordinate, as hops eval) | {:.1f} |\n"
          "| joint-angle MAE (deg) | {:.1f} |\n| reprojection (px) | {:.1f} |\n",
          lite ? "lite" : "full", data, split, samples, found, 100.0 * found / samples, right,
          position_mm / n, joints_deg / n, reprojection / n);
      core::make_directories(eval_out);
      core::write_file_atomic(fs::path(eval_out) / "eval.md", md);
      core::write_file_atomic(fs::path(eval_out) / "eval.json", j.dump(1) + "\n");
      core::write_png(fs::path(eval_out) / "examples.png", core::tile_grid(tiles, 5));
      ctx.save_settings(*ev, fs::path(eval_out) / "settings.json");
      std::cout << md;
    };
  });
}

}  // namespace tograsp::cli
