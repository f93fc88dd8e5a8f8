#include "tograsp/dataset/synth.hpp"

#include <opencv2/imgcodecs.hpp>  // IMREAD_COLOR
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/hand/ik.hpp"
#include "tograsp/render/hand_instances.hpp"

namespace tograsp::dataset {

namespace fs = std::filesystem;
using core::InputError;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr int kObjectLabel = kMaskObject, kHandLabel = kMaskHand;
constexpr double kMinVisible = 1.0 / 3;

nlohmann::json vec(const Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
nlohmann::json box(const cv::Rect& b) {
  return {b.x, b.y, b.width, b.height};
}

Matrix3d random_rotation(core::Rng& rng) {
  Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q.toRotationMatrix();
}

Vector3f random_colour(core::Rng& rng) {
  return Vector3f(static_cast<float>(rng.uniform(0.1, 0.95)),
                  static_cast<float>(rng.uniform(0.1, 0.95)),
                  static_cast<float>(rng.uniform(0.1, 0.95)));
}

// A square box of side max(w, h) centred on `b`, cut from `image` with white beyond its
// borders, resized to `size`.

core::Rng sample_stream(std::uint64_t seed, int index) {
  return core::Rng(seed).derive("synth/" + std::to_string(index));
}

}  // namespace

cv::Rect square_box(const cv::Rect& b) {
  const int side = std::max({2, b.width, b.height});
  return {b.x + b.width / 2 - side / 2, b.y + b.height / 2 - side / 2, side, side};
}

cv::Mat square_crop(const cv::Mat& image, const cv::Rect& b, int size, cv::Rect* used) {
  const cv::Rect sq = square_box(b);
  const int side = sq.width;
  if (used) *used = sq;
  cv::Mat canvas(side, side, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect inside = sq & cv::Rect(0, 0, image.cols, image.rows);
  if (inside.area() > 0) {
    image(inside).copyTo(
        canvas(cv::Rect(inside.x - sq.x, inside.y - sq.y, inside.width, inside.height)));
  }
  cv::Mat out;
  cv::resize(canvas, out, cv::Size(size, size), 0, 0,
             side > size ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

int object_of_sample(std::uint64_t seed, int index, int set_count) {
  return sample_stream(seed, index).uniform_int(0, set_count - 1);
}

nlohmann::json SynthConfig::to_json() const {
  return {{"image_size", image_size},
          {"crop_size", crop_size},
          {"fov_deg", fov_deg},
          {"min_distance", min_distance},
          {"max_distance", max_distance},
          {"shard_size", shard_size},
          {"backgrounds", backgrounds.string()}};
}

void SynthConfig::check() const {
  if (image_size < 16 || image_size > 4096)
    throw InputError("synth", "image size", "16 to 4096 pixels");
  if (crop_size < 8 || crop_size > 4096) throw InputError("synth", "crop size", "8 to 4096 pixels");
  if (!(fov_deg > 5 && fov_deg < 150))
    throw InputError("synth", "field of view", "5 to 150 degrees");
  if (!(min_distance > 0.05 && max_distance >= min_distance && max_distance < 10)) {
    throw InputError("synth", "distance range", "0.05 m < min <= max < 10 m");
  }
  if (shard_size < 1) throw InputError("synth", "shard size", "at least 1");
}

nlohmann::json Sample::labels() const {
  nlohmann::json kp3 = nlohmann::json::array(), kp2 = nlohmann::json::array();
  for (int k = 0; k < hand::kKeypoints; ++k) {
    kp3.push_back(vec(keypoints[k]));
    kp2.push_back({uv[k].x(), uv[k].y()});
  }
  return {{"index", index},
          {"split", split},
          {"category", category},
          {"mesh_id", object_id},
          {"rule", rule},
          {"grasp", grasp},
          {"p_H", vec(T_camera_hand.translation())},
          {"W_H", geometry::rotation_to_json(T_camera_hand.linear())},
          {"beta", std::vector<double>(beta.data(), beta.data() + hand::kJoints)},
          {"keypoints_3d", kp3},
          {"keypoints_2d", kp2},
          {"p_O", vec(T_camera_object.translation())},
          {"W_O", geometry::rotation_to_json(T_camera_object.linear())},
          {"box_hand", box(hand_box)},
          {"box_object", box(object_box)},
          {"crop_hand", box(hand_crop_box)},
          {"crop_object", box(object_crop_box)},
          {"visible_hand", hand_visible},
          {"visible_object", object_visible},
          {"intrinsics", {fx, fy, cx, cy}}};
}

std::vector<GraspSet> load_grasp_sets(const objects::Library& lib,
                                      const objects::CategoryRegistry& reg,
                                      const fs::path& grasps_dir) {
  std::vector<GraspSet> out;
  for (const auto& f : grasp::grasp_files(grasps_dir)) {
    const std::string category = f.parent_path().filename().string(), id = f.stem().string();
    const auto& cat = reg.get(category, f.string());
    const auto entries = lib.entries(category);
    const auto it =
        std::find_if(entries.begin(), entries.end(), [&](const auto& e) { return e.id == id; });
    if (it == entries.end()) {
      throw InputError(f.string(), "object " + category + "/" + id,
                       "an object of the library " + lib.dir().string());
    }
    GraspSet set;
    set.entry = *it;
    set.grasps = grasp::read_grasps(f, cat, &set.rule);
    if (set.grasps.empty()) continue;
    set.mesh = lib.load(*it).mesh;
    set.main_axis = geometry::main_axis(cat.symmetry);
    for (const auto& part : set.mesh.part_names) {
      set.metal.push_back(std::count(cat.metal.begin(), cat.metal.end(), part) > 0);
    }
    out.push_back(std::move(set));
  }
  if (out.empty()) throw InputError(grasps_dir.string(), "", "at least one object with grasps");
  return out;
}

struct SampleGenerator::Impl {
  std::vector<GraspSet> sets;
  hand::HandModel hand;
  SynthConfig config;
  std::uint64_t seed;
  std::vector<cv::Mat> backgrounds;
  mutable render::Scene scene;
  std::vector<int> meshes, instances;
  render::HandInstances hand_instances;
  mutable int shown = -1;

  Impl(std::vector<GraspSet> s, const hand::HandModel& h, const SynthConfig& c, std::uint64_t sd)
      : sets(std::move(s)), hand(h), config(c), seed(sd) {
    config.check();
    for (const auto& set : sets) {
      const int m = scene.add_mesh(set.mesh, {{Vector3f(0.5f, 0.5f, 0.5f)}, 0, 0});
      meshes.push_back(m);
      instances.push_back(scene.add_instance(m, geometry::Pose::Identity(), kObjectLabel));
      scene.set_visible(instances.back(), false);
    }
    hand_instances =
        render::add_hand(scene, hand, {{Vector3f(0.9f, 0.75f, 0.65f)}, 0, 0}, kHandLabel);
    if (!config.backgrounds.empty()) {
      std::vector<fs::path> files;
      std::error_code ec;
      for (const auto& f : fs::directory_iterator(config.backgrounds, ec)) {
        std::string ext = f.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(f.path());
      }
      if (ec)
        throw InputError(config.backgrounds.string(), "", "a readable folder of background images");
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        cv::Mat img = core::read_image(f, cv::IMREAD_COLOR);
        if (img.cols < 16 || img.rows < 16)
          throw InputError(f.string(), "size", "a background of at least 16 x 16 pixels");
        backgrounds.push_back(img);
      }
      if (backgrounds.empty()) {
        throw InputError(config.backgrounds.string(), "",
                         "a folder with at least one PNG or JPEG image");
      }
    }
  }

  cv::Mat background(core::Rng& rng) const {
    const int n = config.image_size;
    cv::Mat bg;
    if (!backgrounds.empty()) {
      const cv::Mat& src =
          backgrounds[rng.uniform_int(0, static_cast<int>(backgrounds.size()) - 1)];
      const int side =
          std::max(16, static_cast<int>(std::min(src.cols, src.rows) * rng.uniform(0.3, 1.0)));
      const cv::Rect r(rng.uniform_int(0, src.cols - side), rng.uniform_int(0, src.rows - side),
                       side, side);
      cv::resize(src(r), bg, cv::Size(n, n), 0, 0, cv::INTER_AREA);
      return bg;
    }
    // Procedural: a gradient between two colours with a few soft shapes.
    bg.create(n, n, CV_8UC3);
    const Vector3f a = random_colour(rng) * 255, b = random_colour(rng) * 255;
    const double angle = rng.uniform(0, 2 * M_PI);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double t =
            0.5 +
            0.5 * (std::cos(angle) * (x - n / 2.0) + std::sin(angle) * (y - n / 2.0)) / (0.7 * n);
        const Vector3f c = a + (b - a) * static_cast<float>(std::clamp(t, 0.0, 1.0));
        bg.at<cv::Vec3b>(y, x) =
            cv::Vec3b(cv::saturate_cast<uchar>(c[2]), cv::saturate_cast<uchar>(c[1]),
                      cv::saturate_cast<uchar>(c[0]));
      }
    for (int k = rng.uniform_int(2, 6); k > 0; --k) {
      const Vector3f c = random_colour(rng) * 255;
      const cv::Point p(rng.uniform_int(0, n - 1), rng.uniform_int(0, n - 1));
      const cv::Scalar colour(c[2], c[1], c[0]);
      if (rng.bernoulli(0.5)) {
        cv::circle(bg, p, rng.uniform_int(n / 16, n / 4), colour, cv::FILLED, cv::LINE_AA);
      } else {
        cv::rectangle(
            bg, cv::Rect(p.x, p.y, rng.uniform_int(n / 8, n / 2), rng.uniform_int(n / 8, n / 2)),
            colour, cv::FILLED);
      }
    }
    cv::GaussianBlur(bg, bg, cv::Size(0, 0), n / 64.0 + 0.5);
    return bg;
  }

  render::Frame shoot(const render::Camera& cam, const render::RenderOptions& opt, int instance,
                      bool object, bool hand_on) const {
    scene.set_visible(instance, object);
    for (int i : hand_instances.instances) scene.set_visible(i, hand_on);
    scene.commit();
    return scene.render(cam, opt);
  }

  Sample generate(int index) const {
    core::Rng rng = sample_stream(seed, index);
    const int o = rng.uniform_int(0, static_cast<int>(sets.size()) - 1);
    const GraspSet& set = sets[o];
    Sample s;
    s.index = index;
    s.split = set.entry.split;
    s.category = set.entry.category;
    s.object_id = set.entry.id;
    s.rule = set.rule;
    const int n = config.image_size;
    render::Camera cam = render::Camera::with_fov(n, n, config.fov_deg * M_PI / 180);
    s.fx = cam.fx, s.fy = cam.fy, s.cx = cam.cx, s.cy = cam.cy;
    // Domain randomisation: colours, texture, skin tone, lights, background.
    render::Appearance look;
    const float steel = static_cast<float>(rng.uniform(0.35, 0.85));
    for (std::size_t p = 0; p < std::max<std::size_t>(1, set.mesh.part_names.size()); ++p) {
      look.part_colours.push_back(p < set.metal.size() && set.metal[p]
                                      ? Vector3f::Constant(steel) + random_colour(rng) * 0.06f
                                      : random_colour(rng));
    }
    look.texture = static_cast<float>(rng.uniform(0.0, 0.35));
    look.texture_seed = rng.next_u64();
    scene.set_appearance(meshes[o], look);
    static const Vector3f kSkins[] = {{0.95f, 0.8f, 0.69f},
                                      {0.87f, 0.68f, 0.55f},
                                      {0.72f, 0.52f, 0.4f},
                                      {0.55f, 0.38f, 0.28f},
                                      {0.38f, 0.26f, 0.19f}};
    const Vector3f skin = kSkins[rng.uniform_int(0, 4)] * static_cast<float>(rng.uniform(0.9, 1.1));
    for (int m : hand_instances.meshes) scene.set_appearance(m, {{skin}, 0, 0});
    render::RenderOptions opt;
    opt.ambient = static_cast<float>(rng.uniform(0.25, 0.45));
    opt.lights.clear();
    for (int l = rng.uniform_int(1, 2); l > 0; --l) {
      const Vector3d towards(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), -1.0);
      opt.lights.push_back({towards.normalized(), static_cast<float>(rng.uniform(0.4, 0.8))});
    }
    opt.background_image = background(rng);
    opt.threads = 1;

    // An egocentric pose: the hand's approach direction points away from the camera, the
    // hand and the object's box in view at 0.25-0.7 m, and at least a third of each
    // silhouette unoccluded.
    const Eigen::AlignedBox3d b = geometry::bounds(set.mesh);
    render::Frame both;
    cv::Mat hand_mask, object_mask;
    bool found = false;
    for (int attempt = 0; attempt < 300 && !found; ++attempt) {
      s.grasp = rng.uniform_int(0, static_cast<int>(set.grasps.size()) - 1);
      const auto& g = set.grasps[s.grasp];
      const Matrix3d r_cam_hand = random_rotation(rng);
      if (r_cam_hand.col(2).z() < 0.0) continue;
      const Matrix3d r_cam_obj = r_cam_hand * g.T_object_hand.linear().transpose();
      const double depth = rng.uniform(config.min_distance, config.max_distance);
      const Vector3d target(depth * (rng.uniform(0.25, 0.75) * n - cam.cx) / cam.fx,
                            depth * (rng.uniform(0.25, 0.75) * n - cam.cy) / cam.fy, depth);
      s.T_camera_object = geometry::make_pose(r_cam_obj, target - r_cam_obj * b.center());
      s.T_camera_hand = s.T_camera_object * g.T_object_hand;
      s.beta = g.beta;
      s.keypoints = hand::posed_keypoints(hand, s.T_camera_hand, g.beta);
      bool inside = true;
      for (int k = 0; k < hand::kKeypoints && inside; ++k) {
        s.uv[k] = cam.project(s.keypoints[k]);
        inside = s.uv[k].allFinite() && s.uv[k].x() >= 1 && s.uv[k].y() >= 1 &&
                 s.uv[k].x() < n - 1 && s.uv[k].y() < n - 1 && s.keypoints[k].z() > 0.05;
      }
      for (int c = 0; c < 8 && inside; ++c) {
        const Eigen::Vector2d uv = cam.project(
            s.T_camera_object * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
        inside = uv.allFinite() && uv.x() >= 0 && uv.y() >= 0 && uv.x() < n && uv.y() < n;
      }
      if (!inside) continue;
      scene.set_pose(instances[o], s.T_camera_object);
      render::pose_hand(scene, hand_instances, hand, s.T_camera_hand, s.beta);
      both = shoot(cam, opt, instances[o], true, true);
      const render::Frame object_alone = shoot(cam, opt, instances[o], true, false);
      const render::Frame hand_alone = shoot(cam, opt, instances[o], false, true);
      hand_mask = both.label == kHandLabel;
      object_mask = both.label == kObjectLabel;
      const int hand_px = cv::countNonZero(hand_mask), object_px = cv::countNonZero(object_mask);
      s.hand_visible =
          hand_px /
          std::max(1.0, static_cast<double>(cv::countNonZero(hand_alone.label == kHandLabel)));
      s.object_visible =
          object_px /
          std::max(1.0, static_cast<double>(cv::countNonZero(object_alone.label == kObjectLabel)));
      found = hand_px > 0 && object_px > 0 && s.hand_visible >= kMinVisible &&
              s.object_visible >= kMinVisible;
    }
    scene.set_visible(instances[o], false);
    if (!found) {
      throw InputError(
          set.entry.category + "/" + set.entry.id, "sample " + std::to_string(index),
          "a pose with the hand and the object in view and visible (raise --max-distance or "
          "the field of view)");
    }
    s.x = both.rgb;
    both.label.convertTo(s.mask, CV_8U);
    // Which end is which: the object's pixels whose surface point lies beyond the box centre
    // along the main axis, from the depth, in the object's frame.
    const geometry::Pose T_object_camera = s.T_camera_object.inverse();
    const int a = set.main_axis;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        if (s.mask.at<uchar>(y, x) != kMaskObject) continue;
        const double z = both.depth.at<float>(y, x);
        const Eigen::Vector3d p((x + 0.5 - cam.cx) / cam.fx * z, (y + 0.5 - cam.cy) / cam.fy * z,
                                z);
        if ((T_object_camera * p)[a] > b.center()[a]) s.mask.at<uchar>(y, x) = kMaskObjectTip;
      }
    }
    s.object_only = cv::Mat(n, n, CV_8UC3, cv::Scalar(255, 255, 255));
    both.rgb.copyTo(s.object_only, object_mask);
    s.hand_box = cv::boundingRect(hand_mask);
    s.object_box = cv::boundingRect(object_mask);
    s.hand_crop = square_crop(s.x, s.hand_box, config.crop_size, &s.hand_crop_box);
    s.object_crop = square_crop(s.object_only, s.object_box, config.crop_size, &s.object_crop_box);
    return s;
  }
};

SampleGenerator::SampleGenerator(std::vector<GraspSet> sets, const hand::HandModel& hand,
                                 const SynthConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(sets), hand, config, seed)) {}
SampleGenerator::~SampleGenerator() = default;
Sample SampleGenerator::generate(int index) const {
  return impl_->generate(index);
}

}  // namespace tograsp::dataset
