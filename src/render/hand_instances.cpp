#include "tograsp/render/hand_instances.hpp"

#include "tograsp/geometry/shapes.hpp"

namespace tograsp::render {

using Eigen::Vector3d;

namespace {
// A frame whose x axis runs from a to b (capsules are symmetric about their axis, so the other
// two axes are free).
geometry::Pose segment_pose(const Vector3d& a, const Vector3d& b) {
  Eigen::Matrix3d r;
  r.col(0) = (b - a).normalized();
  r.col(1) = r.col(0).unitOrthogonal();
  r.col(2) = r.col(0).cross(r.col(1));
  return geometry::make_pose(r, a);
}
}  // namespace

HandInstances add_hand(Scene& scene, const hand::HandModel& model, const Appearance& appearance,
                       int label) {
  HandInstances out;
  for (const hand::Capsule& c : model.pose(hand::Beta::Zero()).capsules) {
    const double length = (c.b - c.a).norm();
    const int mesh = scene.add_mesh(
        geometry::capsule_mesh(Vector3d::Zero(), Vector3d(length, 0, 0), c.radius, 16, 5),
        appearance);
    out.meshes.push_back(mesh);
    out.instances.push_back(scene.add_instance(mesh, geometry::Pose::Identity(), label));
  }
  return out;
}

void pose_hand(Scene& scene, const HandInstances& hand, const hand::HandModel& model,
               const geometry::Pose& T_world_hand, const hand::Beta& beta) {
  const auto capsules = model.pose(beta).capsules;
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    scene.set_pose(hand.instances[i], T_world_hand * segment_pose(capsules[i].a, capsules[i].b));
  }
}

}  // namespace tograsp::render
