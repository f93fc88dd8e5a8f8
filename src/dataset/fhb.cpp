#include "tograsp/dataset/fhb.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/dataset/network_input.hpp"
#include "tograsp/dataset/synth.hpp"
#include "tograsp/hand/ik.hpp"

namespace tograsp::dataset {

namespace fs = std::filesystem;
using core::InputError;

std::vector<FhbFrame> read_fhb(const fs::path& root, const FhbCamera& camera) {
  const fs::path annotations = root / "Hand_pose_annotation_v1";
  if (!fs::is_directory(annotations))
    throw InputError(root.string(), "Hand_pose_annotation_v1", "the FHB annotation folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(annotations))
    if (e.path().filename() == "skeleton.txt") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(annotations.string(), "skeleton.txt", "at least one annotated sequence");
  std::vector<FhbFrame> frames;
  for (const auto& file : files) {
    const fs::path rel = fs::relative(file.parent_path(), annotations);
    const std::vector<fs::path> parts(rel.begin(), rel.end());
    if (parts.size() != 3)
      throw InputError(file.string(), "", "<subject>/<action>/<sequence>/skeleton.txt");
    std::istringstream in(core::read_file(file));
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream fields(line);
      std::vector<double> v;
      for (double x; fields >> x;) v.push_back(x);
      if (!fields.eof() || v.size() != 1 + 3 * hand::kKeypoints ||
          !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
        throw InputError(file.string() + ":" + std::to_string(n), "",
                         "a frame number and 63 finite coordinates (mm)");
      }
      FhbFrame f;
      f.subject = parts[0].string(), f.action = parts[1].string(), f.sequence = parts[2].string();
      f.frame = static_cast<int>(v[0]);
      f.color = root / "Video_files" / rel / "color" / fmt::format("color_{:04d}.jpeg", f.frame);
      for (int k = 0; k < hand::kKeypoints; ++k) {
        const Eigen::Vector4d world(v[1 + 3 * k], v[2 + 3 * k], v[3 + 3 * k], 1.0);
        f.keypoints[k] = (camera.T_camera_world * world).head<3>() / 1000.0;
      }
      frames.push_back(std::move(f));
    }
  }
  return frames;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// The split of a whole sequence, so that neighbouring frames never straddle splits.
std::string split_of(const FhbFrame& f) {
  const auto h = core::stable_hash(f.subject + "/" + f.action + "/" + f.sequence) % 10;
  return h == 0 ? "test" : h == 1 ? "val" : "train";
}

}  // namespace

FhbConvertStats convert_fhb(const fs::path& root, const fs::path& out, const hand::HandModel& hand,
                            const FhbConvertOptions& o, const FhbCamera& camera) {
  if (o.frame_step < 1)
    throw InputError("--frame-step", std::to_string(o.frame_step), "at least 1");
  if (o.shard_size < 1) throw InputError("shard size", std::to_string(o.shard_size), "at least 1");
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_empty(out, ec))
    throw InputError(out.string(), "", "a new output folder");
  std::vector<FhbFrame> frames;
  for (auto& f : read_fhb(root, camera)) {
    if (f.frame % o.frame_step != 0) continue;
    if (o.max_frames > 0 && static_cast<int>(frames.size()) >= o.max_frames) break;
    frames.push_back(std::move(f));
  }
  FhbConvertStats stats;
  stats.frames = static_cast<int>(frames.size());
  const int shards = (stats.frames + o.shard_size - 1) / o.shard_size;
  // The padded square of a 1920 x 1080 frame is 1920 wide: its horizontal field of view.
  const double fov_deg = 2 * std::atan(960.0 / camera.fx) * 180 / M_PI;
  nlohmann::json counts = {{"train", 0}, {"val", 0}, {"test", 0}};
  for (const auto& f : frames) counts[split_of(f)] = counts[split_of(f)].get<int>() + 1;
  const nlohmann::json manifest = {{"format", kDatasetFormat},
                                   {"kind", "hops"},
                                   {"source", "fhb"},
                                   {"count", stats.frames},
                                   {"shards", shards},
                                   {"config",
                                    {{"image_size", o.image_size},
                                     {"crop_size", o.crop_size},
                                     {"fov_deg", fov_deg},
                                     {"shard_size", o.shard_size}}},
                                   {"samples_per_split", counts},
                                   {"objects", nlohmann::json::object()},
                                   {"sources", {{"fhb", root.string()}}}};

  const cv::Mat white_image(o.image_size, o.image_size, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Mat white_crop(o.crop_size, o.crop_size, CV_8UC3, cv::Scalar(255, 255, 255));
  std::mutex mutex;
  double ik_error_sum = 0;
  core::parallel_for(static_cast<std::size_t>(shards), [&](std::size_t s) {
    core::write_dir_atomic(out / "shards" / fmt::format("{:05d}", s), [&](const fs::path& dir) {
      std::string lines;
      int written = 0, missing = 0;
      double ik_error = 0;
      const int first = static_cast<int>(s) * o.shard_size,
                last = std::min(stats.frames, first + o.shard_size);
      for (int i = first; i < last; ++i) {
        const FhbFrame& f = frames[i];
        if (!fs::exists(f.color)) {
          ++missing;
          continue;
        }
        const cv::Mat image = core::read_image(f.color, cv::IMREAD_COLOR);
        render::Camera cam;
        cam.fx = camera.fx, cam.fy = camera.fy, cam.cx = camera.cx, cam.cy = camera.cy;
        cam.width = image.cols, cam.height = image.rows;
        std::vector<cv::Point2f> uv;
        for (const auto& k : f.keypoints) {
          const Eigen::Vector2d p = cam.project(k);
          uv.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        }
        // The keypoints' box grown by a fifth on each side covers the palm and fingertips.
        cv::Rect box = cv::boundingRect(uv);
        box -= cv::Point(box.width / 5, box.height / 5);
        box += cv::Size(2 * (box.width / 5), 2 * (box.height / 5));
        const NetworkInput in =
            network_input(image, cv::Mat(), box, cam, o.image_size, o.crop_size);
        hand::IkOptions ik;
        ik.fit_scale = true;
        const hand::IkResult fit = hand::fit_keypoints(hand, f.keypoints, ik);
        ik_error += fit.mean_error;
        nlohmann::json kp3 = nlohmann::json::array(), kp2 = nlohmann::json::array();
        for (const auto& k : f.keypoints) {
          kp3.push_back(vec(k));
          const Eigen::Vector2d p = in.camera.project(k);
          kp2.push_back({p.x(), p.y()});
        }
        nlohmann::json rows = nlohmann::json::array(), eye = nlohmann::json::array();
        for (int r = 0; r < 3; ++r) {
          const Eigen::Vector3d row = fit.T_frame_hand.linear().row(r);
          rows.push_back(vec(row));
          eye.push_back(vec(Eigen::Vector3d::Unit(r)));
        }
        const std::string stem = fmt::format("{:07d}", i);
        const nlohmann::json files = {{"x", stem + "_x.png"},
                                      {"hand_crop", stem + "_hand.png"},
                                      {"object_only", stem + "_object.png"},
                                      {"object_crop", stem + "_object_crop.png"}};
        core::write_png(dir / files["x"].get<std::string>(), in.x);
        core::write_png(dir / files["hand_crop"].get<std::string>(), in.hand_crop);
        core::write_png(dir / files["object_only"].get<std::string>(), white_image);
        core::write_png(dir / files["object_crop"].get<std::string>(), white_crop);
        const cv::Rect& hb = in.hand_box;
        const nlohmann::json record = {
            {"index", i},
            {"split", split_of(f)},
            {"category", ""},
            {"mesh_id", ""},
            {"p_H", vec(fit.T_frame_hand.translation())},
            {"W_H", rows},
            {"beta", std::vector<double>(fit.beta.data(), fit.beta.data() + hand::kJoints)},
            {"keypoints_3d", kp3},
            {"keypoints_2d", kp2},
            {"p_O", {0, 0, 0}},
            {"W_O", eye},
            {"box_hand", {hb.x, hb.y, hb.width, hb.height}},
            {"crop_hand", {hb.x, hb.y, hb.width, hb.height}},
            {"box_object", {0, 0, o.image_size, o.image_size}},
            {"crop_object", {0, 0, o.image_size, o.image_size}},
            {"visible_hand", 1.0},
            {"visible_object", 0.0},
            {"intrinsics", {in.camera.fx, in.camera.fy, in.camera.cx, in.camera.cy}},
            {"files", files},
            {"fhb",
             {{"subject", f.subject},
              {"action", f.action},
              {"sequence", f.sequence},
              {"frame", f.frame},
              {"ik_error_mm", 1000 * fit.mean_error},
              {"ik_scale", fit.scale}}}};
        lines += record.dump() + "\n";
        ++written;
      }
      core::write_file_atomic(dir / "samples.jsonl", lines);
      std::lock_guard<std::mutex> lock(mutex);
      stats.written += written;
      stats.missing_images += missing;
      ik_error_sum += ik_error;
    });
  });
  core::write_file_atomic(out / "manifest.json", manifest.dump(1) + "\n");
  stats.mean_ik_error_mm = stats.written ? 1000 * ik_error_sum / stats.written : 0;
  return stats;
}

}  // namespace tograsp::dataset
