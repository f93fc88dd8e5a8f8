#include "tograsp/render/renderer.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"

namespace tograsp::render {

using core::InputError;
using Eigen::Vector3d;
using Eigen::Vector3f;

Camera Camera::with_fov(int width, int height, double fov) {
  if (width < 1 || height < 1 || !(fov > 0 && fov < M_PI)) {
    throw InputError("camera", "size / field of view",
                     "positive sizes and a field of view in (0, 180) deg");
  }
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * fov);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

Eigen::Vector2d Camera::project(const Vector3d& p_world) const {
  const Vector3d p = T_world_camera.inverse() * p_world;
  if (p.z() <= 0) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

namespace {

struct MeshRecord {
  RTCScene scene = nullptr;
  std::vector<int> face_parts;
  Appearance appearance;
};

struct InstanceRecord {
  int mesh = -1;
  int label = 0;
  RTCGeometry geometry = nullptr;
  geometry::Pose pose = geometry::Pose::Identity();
  bool visible = true;
};

// A cheap value-noise texture in object coordinates (1 cm cells), in [-1, 1].
float texture_value(const Vector3d& p, std::uint64_t seed) {
  const Eigen::Vector3i c = (p / 0.01).array().floor().cast<int>();
  std::uint64_t h = seed ^ 0x9e3779b97f4a7c15ULL;
  for (int k = 0; k < 3; ++k)
    h = (h ^ static_cast<std::uint64_t>(c[k] + 0x10000)) * 0x100000001b3ULL;
  h ^= h >> 29;
  return static_cast<float>(h % 2001) / 1000.0f - 1.0f;
}

}  // namespace

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<MeshRecord> meshes;
  std::vector<InstanceRecord> instances;
  bool dirty = true;

  Impl() {
    device = rtcNewDevice("threads=1");
    if (!device) throw core::IoError("embree: cannot create a device");
    top = rtcNewScene(device);
  }
  ~Impl() {
    for (auto& i : instances) rtcReleaseGeometry(i.geometry);
    rtcReleaseScene(top);
    for (auto& m : meshes) rtcReleaseScene(m.scene);
    rtcReleaseDevice(device);
  }
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {}
Scene::~Scene() = default;

int Scene::add_mesh(const geometry::Mesh& mesh, const Appearance& appearance) {
  geometry::validate(mesh, "render mesh");
  if (appearance.part_colours.empty())
    throw InputError("render mesh", "appearance", "at least one colour");
  MeshRecord rec;
  rec.scene = rtcNewScene(impl_->device);
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  }
  auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) f[3 * i + k] = static_cast<unsigned>(mesh.faces[i][k]);
  }
  rtcCommitGeometry(g);
  rtcAttachGeometry(rec.scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(rec.scene);
  rec.face_parts = mesh.face_parts;
  rec.appearance = appearance;
  impl_->meshes.push_back(std::move(rec));
  return static_cast<int>(impl_->meshes.size()) - 1;
}

void Scene::set_appearance(int mesh_id, const Appearance& appearance) {
  if (appearance.part_colours.empty())
    throw InputError("render mesh", "appearance", "at least one colour");
  impl_->meshes.at(static_cast<std::size_t>(mesh_id)).appearance = appearance;
}

int Scene::add_instance(int mesh_id, const geometry::Pose& pose, int label) {
  if (mesh_id < 0 || mesh_id >= static_cast<int>(impl_->meshes.size())) {
    throw InputError("render instance", "mesh id " + std::to_string(mesh_id),
                     "a mesh added to the scene");
  }
  if (label < 1 || label > 65535) throw InputError("render instance", "label", "1 to 65535");
  InstanceRecord rec;
  rec.mesh = mesh_id;
  rec.label = label;
  rec.geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(rec.geometry, impl_->meshes[mesh_id].scene);
  const unsigned id = rtcAttachGeometry(impl_->top, rec.geometry);
  if (id != impl_->instances.size()) throw core::IoError("embree: unexpected instance id");
  impl_->instances.push_back(rec);
  set_pose(static_cast<int>(id), pose);
  return static_cast<int>(id);
}

void Scene::set_pose(int instance, const geometry::Pose& pose) {
  InstanceRecord& rec = impl_->instances.at(static_cast<std::size_t>(instance));
  rec.pose = pose;
  float m[16];
  const Eigen::Matrix4d t = pose.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[4 * c + r] = static_cast<float>(t(r, c));
  rtcSetGeometryTransform(rec.geometry, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, m);
  rtcCommitGeometry(rec.geometry);
  impl_->dirty = true;
}

void Scene::set_visible(int instance, bool visible) {
  InstanceRecord& rec = impl_->instances.at(static_cast<std::size_t>(instance));
  if (rec.visible == visible) return;
  rec.visible = visible;
  if (visible) {
    rtcEnableGeometry(rec.geometry);
  } else {
    rtcDisableGeometry(rec.geometry);
  }
  rtcCommitGeometry(rec.geometry);
  impl_->dirty = true;
}

void Scene::commit() {
  rtcCommitScene(impl_->top);
  impl_->dirty = false;
}

Frame Scene::render(const Camera& cam, const RenderOptions& opt) const {
  if (impl_->dirty) throw InputError("render", "scene", "commit() after the last change");
  if (cam.width < 1 || cam.height < 1 || !(cam.fx > 0) || !(cam.fy > 0)) {
    throw InputError("render", "camera", "positive image size and focal lengths");
  }
  if (!opt.background_image.empty() &&
      (opt.background_image.type() != CV_8UC3 || opt.background_image.cols != cam.width ||
       opt.background_image.rows != cam.height)) {
    throw InputError("render", "background image", "a BGR image of the frame's size");
  }
  Frame out;
  out.rgb.create(cam.height, cam.width, CV_8UC3);
  out.depth = cv::Mat::zeros(cam.height, cam.width, CV_32F);
  out.label = cv::Mat::zeros(cam.height, cam.width, CV_16U);
  out.part = cv::Mat(cam.height, cam.width, CV_8U, cv::Scalar(255));
  const Eigen::Matrix3d r = cam.T_world_camera.linear();
  const Vector3d origin = cam.T_world_camera.translation();
  const int rows_per_task = 8;
  const int tasks = (cam.height + rows_per_task - 1) / rows_per_task;
  core::parallel_for(
      static_cast<std::size_t>(tasks),
      [&](std::size_t task) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        const int y0 = static_cast<int>(task) * rows_per_task;
        for (int y = y0; y < std::min(cam.height, y0 + rows_per_task); ++y) {
          for (int x = 0; x < cam.width; ++x) {
            const Vector3d ray_cam((x + 0.5 - cam.cx) / cam.fx, (y + 0.5 - cam.cy) / cam.fy, 1.0);
            const Vector3d dir = r * ray_cam;
            RTCRayHit rh;
            rh.ray.org_x = static_cast<float>(origin.x());
            rh.ray.org_y = static_cast<float>(origin.y());
            rh.ray.org_z = static_cast<float>(origin.z());
            rh.ray.dir_x = static_cast<float>(dir.x());
            rh.ray.dir_y = static_cast<float>(dir.y());
            rh.ray.dir_z = static_cast<float>(dir.z());
            rh.ray.tnear = 0.0f;
            rh.ray.tfar = std::numeric_limits<float>::infinity();
            rh.ray.mask = 0xFFFFFFFFu;
            rh.ray.flags = 0;
            rh.ray.time = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(impl_->top, &context, &rh);
            cv::Vec3b& px = out.rgb.at<cv::Vec3b>(y, x);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
              if (opt.background_image.empty()) {
                for (int c = 0; c < 3; ++c)
                  px[2 - c] = cv::saturate_cast<uchar>(255.0f * opt.background[c]);
              } else {
                px = opt.background_image.at<cv::Vec3b>(y, x);
              }
              continue;
            }
            const InstanceRecord& inst = impl_->instances[rh.hit.instID[0]];
            const MeshRecord& mesh = impl_->meshes[static_cast<std::size_t>(inst.mesh)];
            // Ray parameter t along an unnormalised direction with z = 1 in the camera frame
            // is the depth.
            out.depth.at<float>(y, x) = rh.ray.tfar;
            out.label.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(inst.label);
            const int part = mesh.face_parts.empty() ? -1 : mesh.face_parts[rh.hit.primID];
            if (part >= 0 && part < 255) out.part.at<uchar>(y, x) = static_cast<uchar>(part);
            // Embree reports instanced hits' normals in the mesh frame.
            Vector3d n =
                inst.pose.linear() * Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
            if (n.dot(dir) > 0) n = -n;
            const auto& colours = mesh.appearance.part_colours;
            Vector3f colour =
                colours[part >= 0 && part < static_cast<int>(colours.size()) ? part : 0];
            if (mesh.appearance.texture > 0) {
              const Vector3d hit_world = origin + dir * rh.ray.tfar;
              const float t =
                  texture_value(inst.pose.inverse() * hit_world, mesh.appearance.texture_seed);
              colour *= 1.0f + mesh.appearance.texture * t;
            }
            float shade = opt.ambient;
            for (const Light& l : opt.lights)
              shade += l.intensity * static_cast<float>(std::max(0.0, n.dot(l.towards)));
            for (int c = 0; c < 3; ++c)
              px[2 - c] = cv::saturate_cast<uchar>(255.0f * colour[c] * shade);
          }
        }
      },
      opt.threads);
  return out;
}

cv::Mat render_preview(const geometry::Mesh& mesh, const std::vector<Eigen::Vector3f>& part_colours,
                       const Eigen::Matrix3d& view, int size) {
  Scene scene;
  scene.add_instance(scene.add_mesh(mesh, {part_colours, 0, 0}), geometry::Pose::Identity(), 1);
  scene.commit();
  const Eigen::AlignedBox3d box = geometry::bounds(mesh);
  const double radius = 0.5 * box.sizes().norm(), distance = 20 * radius;
  Camera cam = Camera::with_fov(size, size, 2 * std::atan(1.1 * radius / distance));
  Eigen::Matrix3d r;
  r.col(0) = view.row(0).transpose();
  r.col(1) = -view.row(1).transpose();
  r.col(2) = -view.row(2).transpose();
  cam.T_world_camera = geometry::make_pose(r, box.center() + distance * view.row(2).transpose());
  RenderOptions opt;
  opt.lights = {
      {(view.row(2).transpose() + 0.5 * view.row(1).transpose() + 0.3 * view.row(0).transpose())
           .normalized(),
       0.65f}};
  return scene.render(cam, opt).rgb;
}

cv::Mat render_face_values(const geometry::Mesh& mesh, const std::vector<float>& values,
                           const std::function<Eigen::Vector3f(double)>& colour,
                           const Eigen::Matrix3d& view, int size, int levels) {
  if (values.size() != mesh.faces.size())
    throw core::InputError("face values", std::to_string(values.size()), "one per face");
  // The renderer colours faces by part: parts become value levels.
  geometry::Mesh binned = mesh;
  binned.part_names.assign(static_cast<std::size_t>(levels), "");
  binned.face_parts.resize(mesh.faces.size());
  std::vector<Eigen::Vector3f> colours;
  for (int b = 0; b < levels; ++b) colours.push_back(colour((b + 0.5) / levels));
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    binned.face_parts[f] = std::clamp(static_cast<int>(values[f] * levels), 0, levels - 1);
  return render_preview(binned, colours, view, size);
}

}  // namespace tograsp::render
