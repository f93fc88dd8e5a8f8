#include "tograsp/grasp/gripper.hpp"

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::grasp {

using core::InputError;
using Eigen::Vector3d;

Gripper Gripper::from_config(const core::Config& c) {
  c.check_keys({"name", "max_opening", "finger_length", "finger_width", "finger_thickness",
                "pad_depth", "palm", "max_force"});
  Gripper g;
  g.name = c.get<std::string>("name");
  if (g.name.empty() || g.name.size() > 64 ||
      g.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-") != std::string::npos)
    throw InputError(c.where("name"), g.name, "1-64 lower-case letters, digits and '-'");
  auto positive = [&](const std::string& key, double& v) {
    v = c.get<double>(key);
    if (!(v > 0)) throw InputError(c.where(key), "", "a positive value");
  };
  positive("max_opening", g.max_opening);
  positive("finger_length", g.finger_length);
  positive("finger_width", g.finger_width);
  positive("finger_thickness", g.finger_thickness);
  positive("pad_depth", g.pad_depth);
  positive("max_force", g.max_force);
  const auto palm = c.get<std::vector<double>>("palm");
  if (palm.size() != 3 || !(palm[0] > 0 && palm[1] > 0 && palm[2] > 0))
    throw InputError(c.where("palm"), "", "three positive sizes [x, y, z]");
  g.palm = Vector3d(palm[0], palm[1], palm[2]);
  if (g.pad_depth > g.finger_length)
    throw InputError(c.where("pad_depth"), "", "at most finger_length");
  return g;
}

Gripper Gripper::builtin() {
  static const Gripper g =
      from_config(core::Config::parse(builtin_configs::kGripper, "<builtin>/gripper.yaml"));
  return g;
}

Gripper Gripper::load(const std::filesystem::path& file) {
  if (file.empty()) return builtin();
  if (!std::filesystem::is_regular_file(file))
    throw InputError(file.string(), "", "a gripper YAML file (configs/gripper*.yaml)");
  return from_config(core::Config::load(file));
}

nlohmann::json Gripper::to_json() const {
  return {{"name", name},
          {"max_opening", max_opening},
          {"finger_length", finger_length},
          {"finger_width", finger_width},
          {"finger_thickness", finger_thickness},
          {"pad_depth", pad_depth},
          {"palm", {palm.x(), palm.y(), palm.z()}},
          {"max_force", max_force}};
}

void Gripper::check_labels(const std::filesystem::path& dir) const {
  const auto file = dir / "gripper.json";
  if (std::filesystem::exists(file))
    check_same(nlohmann::json::parse(core::read_file(file), nullptr, false), file.string());
  else if (std::filesystem::is_directory(dir) && !std::filesystem::is_empty(dir))
    check_same(nullptr, dir.string());
}

std::string Gripper::folder(const std::string& base) const {
  return name == builtin().name ? base : base + "-" + name;
}

void Gripper::check_same(const nlohmann::json& recorded, const std::string& where) const {
  const nlohmann::json made_for = recorded.is_null() ? builtin().to_json() : recorded;
  if (made_for == to_json()) return;
  throw InputError(where, "gripper",
                   "one made for this gripper, '" + name + "' (it was made for '" +
                       (made_for.is_object() ? made_for.value("name", std::string("?")) : "?") +
                       "' with other sizes: make it again with --gripper, or pass that gripper)");
}

std::vector<Gripper::Box> Gripper::boxes(double opening) const {
  // The fingertips reach pad_depth / 2 beyond the TCP; the palm's face is finger_length behind
  // them.
  const double tip = pad_depth / 2, base = tip - finger_length;
  std::vector<Box> out;
  out.push_back({Vector3d(0, 0, base - palm.z() / 2), palm / 2});
  for (const double side : {-1.0, 1.0}) {
    out.push_back({Vector3d(side * (opening + finger_thickness) / 2, 0, (tip + base) / 2),
                   Vector3d(finger_thickness, finger_width, finger_length) / 2});
  }
  return out;
}

geometry::Pose gripper_pose(const SurfaceGrasp& g) {
  if (!(std::abs(g.normal.norm() - 1) < 1e-6))
    throw InputError("gripper pose", "normal", "a unit vector");
  const Vector3d z = -g.normal, r = roll_reference(g.normal);
  const Vector3d x = std::cos(g.roll) * r + std::sin(g.roll) * z.cross(r);
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return geometry::make_pose(R, g.point + g.offset * g.normal);
}

SurfaceGrasp grasp_of_gripper(const geometry::Pose& T, const geometry::Mesh& mesh) {
  const Vector3d z = T.linear().col(2), tcp = T.translation();
  // From well behind the gripper, along the approach.
  const double back = 10 * geometry::bounds(mesh).sizes().norm() + (tcp).norm();
  std::size_t face = 0;
  const double t = geometry::first_hit(mesh, tcp - back * z, z, &face);
  if (t < 0) throw InputError("gripper pose", "approach axis", "a line that meets the mesh");
  SurfaceGrasp g;
  g.point = tcp - back * z + t * z;
  g.normal = geometry::face_normal(mesh, face);
  if (g.normal.dot(z) > 0) g.normal = -g.normal;
  g.offset = (tcp - g.point).dot(g.normal);
  g.roll = roll_of(g.normal, T.linear().col(0));
  return g;
}

}  // namespace tograsp::grasp
