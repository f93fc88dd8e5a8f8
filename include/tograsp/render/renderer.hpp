#pragma once
// Ray-cast rendering with Embree 3: meshes are added once (one BVH each) and placed as
// instances, so posing objects and rigid hand links costs only a top-level rebuild. Outputs
// RGB (Lambert + ambient, per-part colours, optional procedural texture), metric depth,
// instance labels and part indices, for a pinhole camera in the OpenCV frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/transform.hpp"

namespace tograsp::render {

struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  int width = 0, height = 0;
  geometry::Pose T_world_camera = geometry::Pose::Identity();  // camera: x right, y down, z forward

  // Square pixels, principal point at the image centre. Throws InputError for bad sizes.
  static Camera with_fov(int width, int height, double horizontal_fov_rad);
  // Pixel coordinates (u, v) of a world point; NaN if it is not in front of the camera.
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const;
};

struct Appearance {
  std::vector<Eigen::Vector3f> part_colours;  // RGB in [0, 1], one per part (or one in all)
  float texture = 0;                          // procedural texture amplitude, 0 = flat colour
  std::uint64_t texture_seed = 0;
};

struct Light {
  Eigen::Vector3d towards;  // unit direction from the scene towards the light, world frame
  float intensity = 0.7f;
};

struct RenderOptions {
  float ambient = 0.35f;
  std::vector<Light> lights = {{Eigen::Vector3d(0.3, -0.5, -1.0).normalized(), 0.7f}};
  Eigen::Vector3f background = Eigen::Vector3f::Ones();  // RGB, when no image is given
  cv::Mat background_image;                              // optional CV_8UC3 (BGR) of the frame size
  int threads = 0;                                       // 0: core::default_threads()
};

struct Frame {
  cv::Mat rgb;    // CV_8UC3, BGR (OpenCV's order)
  cv::Mat depth;  // CV_32F, metres along the camera z axis, 0 where nothing is hit
  cv::Mat label;  // CV_16U, instance label, 0 for background
  cv::Mat part;   // CV_8U, part index of the hit face, 255 for background or unlabelled
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Builds the mesh's BVH once; returns its id. Throws InputError for an invalid mesh or an
  // appearance without colours.
  int add_mesh(const geometry::Mesh& mesh, const Appearance& appearance);
  // Changes how a mesh looks (domain randomisation); throws InputError without colours.
  void set_appearance(int mesh_id, const Appearance& appearance);
  // Places mesh `mesh_id` at T_world_mesh with `label` (1-65535) in the label image.
  int add_instance(int mesh_id, const geometry::Pose& T_world_mesh, int label);
  void set_pose(int instance, const geometry::Pose& T_world_mesh);
  // Instances hidden by set_visible(false) are neither seen nor cast shadows.
  void set_visible(int instance, bool visible);
  // Must be called after adding or moving instances, before rendering.
  void commit();

  Frame render(const Camera& camera, const RenderOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A mesh alone on white, seen along -view.row(2) with view.row(1) up (rows: image right, image
// up, towards the viewer), from far enough to look nearly orthographic and fill most of a
// size x size BGR image.
cv::Mat render_preview(const geometry::Mesh& mesh, const std::vector<Eigen::Vector3f>& part_colours,
                       const Eigen::Matrix3d& view, int size);

// render_preview of a mesh coloured per face by colour(value[f]) (value in [0, 1], quantised
// to `levels` colours). Throws InputError unless there is one value per face.
cv::Mat render_face_values(const geometry::Mesh& mesh, const std::vector<float>& values,
                           const std::function<Eigen::Vector3f(double)>& colour,
                           const Eigen::Matrix3d& view, int size, int levels = 16);

}  // namespace tograsp::render
