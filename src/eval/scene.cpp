// The benchmark's scenes: objects, views of them as the robot sees them, their feasible
// candidates and the part test of a grasp.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/eval/execution.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/robot/tag.hpp"

namespace tograsp::eval {

using core::InputError;
using Eigen::Vector3d;

// The nearest hit of rays along the finger, a quarter pad apart (a thin handle passes between
// some of them). The rules' approach terms are for the human palm and do not apply to the gripper.
std::array<FingerContact, 2> finger_contacts(const geometry::Mesh& mesh, const geometry::Pose& T,
                                             const grasp::Gripper& gripper) {
  const Vector3d x = T.linear().col(0), y = T.linear().col(1), z = T.linear().col(2);
  // From the fingertip to the palm (the finger's box): the lift trial's fingers hold with their
  // whole inner face, so a thin part the pads pass under is met by the finger above them.
  const auto finger = gripper.boxes(gripper.max_opening)[1];
  const double tip = finger.centre.z() + finger.half.z(), length = 2 * finger.half.z();
  const int rays = static_cast<int>(std::ceil(4 * length / gripper.pad_depth - 1e-9));
  // Every ray lies in the plane through the TCP spanned by x and z: only the faces it cuts can
  // stop one.
  const double at_tcp = y.dot(T.translation());
  std::vector<std::size_t> cut;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    double lo = 1e300, hi = -1e300;
    for (const int v : mesh.faces[f]) {
      const double d = y.dot(mesh.vertices[v]) - at_tcp;
      lo = std::min(lo, d), hi = std::max(hi, d);
    }
    if (lo <= 1e-9 && hi >= -1e-9) cut.push_back(f);
  }
  std::array<FingerContact, 2> out;
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? -1.0 : 1.0;
    double nearest = gripper.max_opening;
    auto& c = out[static_cast<std::size_t>(s)];
    for (int k = 0; k <= rays; ++k) {
      const Vector3d from =
          T.translation() + side * gripper.max_opening / 2 * x + (tip - length * k / rays) * z;
      std::size_t face = 0;
      const double t = geometry::first_hit(mesh, cut, from, -side * x, &face);
      if (t >= 0 && t <= nearest)
        nearest = t, c.face = static_cast<int>(face), c.point = from - side * t * x;
    }
    if (c.face >= 0 && mesh.has_parts()) c.part = mesh.face_parts[static_cast<std::size_t>(c.face)];
  }
  return out;
}

bool fingers_on_task(const geometry::Mesh& mesh, const geometry::Pose& T,
                     const grasp::PartRule& rule, const grasp::Gripper& gripper,
                     const Eigen::AlignedBox3d& box) {
  for (const auto& c : finger_contacts(mesh, T, gripper))
    if (c.face < 0 || !rule.allows(c.part, c.point, box.min(), box.max())) return false;
  return true;
}

BenchObject flatten_handle(const BenchObject& object, double thickness) {
  const auto& m = object.mesh;
  const auto it = std::find(m.part_names.begin(), m.part_names.end(), "handle");
  std::vector<Vector3d> handle;
  for (std::size_t f = 0; f < m.faces.size() && it != m.part_names.end(); ++f)
    if (m.face_parts[f] == it - m.part_names.begin())
      for (const int v : m.faces[f]) handle.push_back(m.vertices[v]);
  if (handle.empty()) throw InputError(object.id, "parts", "a handle to make thinner");
  Eigen::AlignedBox3d box;
  for (const auto& p : handle) box.extend(p);
  Eigen::AlignedBox1d middle;
  for (const auto& p : handle)
    if (std::abs(p.x() - box.center().x()) <= 0.05 * box.sizes().x())
      middle.extend(p.segment<1>(2));
  const double now = middle.isEmpty() ? box.sizes().z() : middle.sizes()(0);
  BenchObject flat = object;
  for (auto& v : flat.mesh.vertices) v.z() *= thickness / now;
  const double mm = 1000 * thickness;
  flat.id = fmt::format("{}_{:g}mm", object.id, mm);
  flat.source = fmt::format("flat, {:g} mm handle", mm);
  flat.flat = true;
  return flat;
}

BenchView bench_view(const BenchObject& ob, const ExecutionOptions& o, core::Rng& rng) {
  robot::SceneOptions scene;
  scene.yaw_deg = rng.uniform(-o.max_yaw_deg, o.max_yaw_deg);
  scene.depth_noise = 0.001;
  robot::SegmentOptions seg_options;
  if (!ob.flat && std::count(o.on_rest.begin(), o.on_rest.end(), ob.category) &&
      o.rest_height > 0) {
    scene.rest_height = o.rest_height;
    // The rest's top is hidden under the object; its sides end there, half a mm below.
    seg_options.tag_box.min.z() = o.rest_height + 5e-4;
  }
  BenchView b{robot::simulate_view(ob.mesh, scene, rng.next_u64()), std::nullopt, "no tag"};
  auto tags = robot::detect_tags(b.sim.view.rgb, b.sim.view.camera, scene.family, scene.tag_size);
  if (tags.empty()) return b;
  b.failure = "no object";
  robot::refine_tag_pose(tags[0], b.sim.view);
  try {
    b.seg =
        robot::segment_object(b.sim.view, tags[0].T_camera_tag, std::nullopt, seg_options, ob.id);
  } catch (const InputError& e) {
    spdlog::debug("{}: {}", ob.id, e.what());
  }
  return b;
}

std::vector<robot::RankedGrasp> feasible_sample(const robot::SimulatedView& sim,
                                                const robot::Segmentation& seg,
                                                const ExecutionOptions& opt, int count,
                                                core::Rng rng, bool& any) {
  auto every = opt.candidates;
  every.min_task = every.min_stability = 0, every.fallback = false;
  every.top_k = std::numeric_limits<int>::max();
  const robot::Scorer ones = [](const geometry::VoxelGrid&,
                                const std::vector<grasp::SurfaceGrasp>& g, std::vector<float>& t,
                                std::vector<float>& s) {
    t.assign(g.size(), 1.f), s.assign(g.size(), 1.f);
  };
  const auto feasible =
      robot::select_grasps(sim.view, seg, ones, opt.gripper, {}, nullptr, every).top;
  any = !feasible.empty();
  std::vector<std::size_t> order(feasible.size());
  std::iota(order.begin(), order.end(), 0);
  rng.shuffle(order);
  order.resize(std::min(order.size(), static_cast<std::size_t>(count)));
  std::vector<robot::RankedGrasp> sample;
  for (const std::size_t i : order) {
    sample.push_back(feasible[i]);
    sample.back().T_object_gripper = sim.T_camera_object.inverse() * feasible[i].T_camera_gripper;
  }
  return sample;
}

}  // namespace tograsp::eval
