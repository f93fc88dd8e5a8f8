#include "tograsp/robot/simulate.hpp"

#include <cmath>
#include <random>
#include <vector>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/shapes.hpp"
#include "tograsp/objects/sheet.hpp"
#include "tograsp/robot/tag.hpp"

namespace tograsp::robot {

using Eigen::Vector3d;

SimulatedView simulate_view(const geometry::Mesh& object, const SceneOptions& o,
                            std::uint64_t seed) {
  geometry::validate(object, "simulated view: object");
  if (!(o.distance > 0) || !(o.fov_deg > 0 && o.fov_deg < 170))
    throw core::InputError("simulated view", "distance, fov_deg", "a positive distance and fov");
  // The object in its canonical orientation (turned by yaw), resting on the table.
  geometry::Pose T_world_object = geometry::Pose::Identity();
  T_world_object.linear() = Eigen::AngleAxisd(o.yaw_deg * M_PI / 180, Vector3d::UnitZ()).matrix();
  geometry::Mesh turned = object;
  geometry::transform(turned, T_world_object);
  const auto b = geometry::bounds(turned);
  if (!(o.rest_height >= 0 && o.rest_height < 1))
    throw core::InputError("simulated view", "rest_height", "a height in [0, 1) m");
  T_world_object.translation() =
      Vector3d(o.object_at.x() - b.center().x(), o.object_at.y() - b.center().y(),
               o.rest_height - b.min().z());

  render::Scene scene;
  const auto table =
      scene.add_mesh(geometry::box_mesh(Vector3d(0, 0.1, -0.01), Vector3d(0.6, 0.6, 0.01)),
                     {{{0.72f, 0.6f, 0.45f}}, 0.12f, seed});
  const auto tag = scene.add_mesh(tag_mesh(o.family, o.tag_id, o.tag_size),
                                  {{{0.05f, 0.05f, 0.05f}, {0.95f, 0.95f, 0.95f}}, 0.f, 0});
  const auto obj = scene.add_mesh(object, {objects::sheet_part_colours(object), 0.f, 0});
  scene.add_instance(table, geometry::Pose::Identity(), kTableLabel);
  geometry::Pose T_world_tag = geometry::Pose::Identity();
  T_world_tag.translation().z() = 5e-4;  // printed on a sheet, just above the table
  scene.add_instance(tag, T_world_tag, kTagLabel);
  scene.add_instance(obj, T_world_object, kObjectLabel);
  if (o.rest_height > 0) {
    geometry::Pose T_world_rest = geometry::Pose::Identity();
    T_world_rest.linear() = T_world_object.linear();
    T_world_rest.translation() << o.object_at, o.rest_height / 2;
    const auto rest = scene.add_mesh(
        geometry::box_mesh(Vector3d::Zero(), Vector3d(0.015, 0.005, o.rest_height / 2)),
        {{{0.3f, 0.3f, 0.35f}}, 0.f, 0});
    scene.add_instance(rest, T_world_rest, kRestLabel);
  }
  scene.commit();

  // The camera looks at the middle of tag and object from the given direction.
  const Vector3d target(o.object_at.x() / 2, o.object_at.y() / 2, 0.04);
  const double el = o.elevation_deg * M_PI / 180, az = o.azimuth_deg * M_PI / 180;
  const Vector3d dir = Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el)),
                 z = -dir, x = z.cross(Vector3d::UnitZ()).normalized();
  render::Camera cam = render::Camera::with_fov(o.width, o.height, o.fov_deg * M_PI / 180);
  cam.T_world_camera.linear() << x, z.cross(x), z;
  // Farther than `distance` when needed for the whole object and tag to be in the image, with
  // a border of 5 % of the image (a tall bottle's neck would leave it otherwise).
  const Eigen::AlignedBox3d object_box = b.translated(T_world_object.translation());
  std::vector<Vector3d> corners;
  for (int k = 0; k < 8; ++k)
    corners.push_back(object_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  for (const double sx : {-0.5, 0.5})
    for (const double sy : {-0.5, 0.5}) corners.emplace_back(sx * o.tag_size, sy * o.tag_size, 0);
  const auto in_view = [&](double d) {
    cam.T_world_camera.translation() = target + d * dir;
    for (const auto& p : corners) {
      const Eigen::Vector2d uv = cam.project(p);
      if (!(uv.x() > 0.05 * o.width && uv.x() < 0.95 * o.width && uv.y() > 0.05 * o.height &&
            uv.y() < 0.95 * o.height))
        return false;
    }
    return true;
  };
  double distance = o.distance;
  while (!in_view(distance) && distance < 20 * o.distance) distance *= 1.05;
  cam.T_world_camera.translation() = target + distance * dir;

  SimulatedView s;
  s.frame = scene.render(cam, {});
  if (o.depth_noise > 0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.f, static_cast<float>(o.depth_noise));
    for (int r = 0; r < s.frame.depth.rows; ++r)
      for (int c = 0; c < s.frame.depth.cols; ++c) {
        float& d = s.frame.depth.at<float>(r, c);
        if (d > 0) d += noise(rng);
      }
  }
  s.view = view_of_frame(s.frame, cam);
  const geometry::Pose T_camera_world = cam.T_world_camera.inverse();
  s.T_camera_tag = T_camera_world * T_world_tag;
  s.T_camera_object = T_camera_world * T_world_object;
  const Vector3d n = T_camera_world.linear() * Vector3d::UnitZ();
  s.table << n, -n.dot(T_camera_world.translation());
  return s;
}

}  // namespace tograsp::robot
