#include "tograsp/sim/stability.hpp"

#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <vector>

#include "tograsp/core/error.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/sampling.hpp"

namespace tograsp::sim {

using core::InputError;
using Eigen::Vector3d;

namespace {

// The faces of part `part` (all faces for -1) as a mesh of their own.
geometry::Mesh piece(const geometry::Mesh& m, int part) {
  geometry::Mesh out;
  std::map<int, int> index;
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    if (part >= 0 && m.face_parts[f] != part) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      const auto it = index.emplace(m.faces[f][k], static_cast<int>(out.vertices.size())).first;
      if (it->second == static_cast<int>(out.vertices.size()))
        out.vertices.push_back(m.vertices[m.faces[f][k]]);
      t[k] = it->second;
    }
    out.faces.push_back(t);
  }
  return out;
}

std::string vec(const Vector3d& v) {
  return fmt::format("{:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z());
}

// Frees a MuJoCo model, its data and the virtual files on every path out.
struct Loaded {
  mjVFS* vfs = nullptr;
  mjModel* model = nullptr;
  mjData* data = nullptr;
  ~Loaded() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
    if (vfs) {
      mj_deleteVFS(vfs);
      delete vfs;
    }
  }
};

}  // namespace

struct LiftTrial::Impl {
  grasp::Gripper gripper;
  LiftOptions options;
  std::vector<std::string> stl;  // binary STL of each convex piece
};

LiftTrial::LiftTrial(const geometry::Mesh& mesh, const grasp::Gripper& gripper,
                     const LiftOptions& options)
    : impl_(std::make_unique<Impl>()) {
  geometry::validate(mesh, "lift trial mesh");
  impl_->gripper = gripper;
  impl_->options = options;
  const int parts = mesh.has_parts() ? static_cast<int>(mesh.part_names.size()) : 0;
  for (int p = parts ? 0 : -1; p < parts; ++p) {
    const geometry::Mesh m = piece(mesh, p);
    // A hull needs volume: skip empty and flat pieces.
    if (m.faces.empty() || geometry::bounds(m).sizes().minCoeff() < 1e-4) continue;
    impl_->stl.push_back(geometry::mesh_file_bytes(m, ".stl"));
  }
  if (impl_->stl.empty())
    throw InputError("lift trial mesh", "parts", "at least one piece with volume");
}

LiftTrial::~LiftTrial() = default;

LiftResult LiftTrial::run(const geometry::Pose& T) const {
  return run(T, impl_->options.friction);
}

LiftResult LiftTrial::run(const geometry::Pose& T, double friction) const {
  const auto& g = impl_->gripper;
  const auto& o = impl_->options;
  const double open = g.max_opening, tip = g.pad_depth / 2, base = tip - g.finger_length;
  const Eigen::Quaterniond q(T.linear());
  // World = object frame. Gravity, once on, pulls the object along the approach, out of the
  // fingers: the palm cannot carry it, only the pads' friction.
  std::string object, assets;
  for (std::size_t i = 0; i < impl_->stl.size(); ++i) {
    assets += fmt::format("<mesh name=\"p{}\" file=\"p{}.stl\"/>", i, i);
    object += fmt::format("<geom type=\"mesh\" mesh=\"p{}\" density=\"{}\"/>", i, o.density);
  }
  std::string fingers;
  for (const int side : {-1, 1}) {
    const double x = side * (open + g.finger_thickness) / 2, inner = -side * g.finger_thickness / 2;
    // Two capsules across the pad, standing 1 mm proud of the finger's inner face: a flat box
    // on a mesh gets one contact at an arbitrary edge and tilts the object.
    const double r = 0.003, px = inner - side * (0.001 - r);
    std::string pads;
    for (const double z : {tip - g.pad_depth / 4, tip - 3 * g.pad_depth / 4}) {
      const double zl = z - (tip + base) / 2;
      pads += fmt::format(
          "<geom type=\"capsule\" size=\"{}\" fromto=\"{} {} {} {} {} {}\" mass=\"0.01\"/>", r, px,
          -g.finger_width / 2 + r, zl, px, g.finger_width / 2 - r, zl);
    }
    fingers += fmt::format(
        "<body name=\"{}\" pos=\"{} 0 {}\"><joint name=\"{}\" type=\"slide\" axis=\"{} 0 0\" "
        "range=\"0 {}\" damping=\"300\"/><geom type=\"box\" size=\"{}\" mass=\"0.05\"/>{}</body>",
        side < 0 ? "left" : "right", x, (tip + base) / 2, side < 0 ? "left" : "right", -side,
        open / 2, vec(Vector3d(g.finger_thickness, g.finger_width, g.finger_length) / 2), pads);
  }
  const std::string xml = fmt::format(
      R"(<mujoco model="lift"><compiler angle="radian" autolimits="true"/>
<option timestep="{}" gravity="0 0 0" cone="elliptic" impratio="10"/>
<default><geom condim="4" friction="{} 0.005 0.0001" solref="0.004 1"/></default>
<asset>{}</asset>
<worldbody>
<body name="object"><freejoint/>{}</body>
<body name="carriage" pos="{}">
<joint name="cx" type="slide" axis="1 0 0" damping="200"/>
<joint name="cy" type="slide" axis="0 1 0" damping="200"/>
<joint name="cz" type="slide" axis="0 0 1" damping="200"/>
<inertial pos="0 0 0" mass="0.5" diaginertia="0.01 0.01 0.01"/>
<body name="palm" quat="{} {} {} {}">
<geom type="box" pos="0 0 {}" size="{}" mass="0.5"/>{}
</body></body></worldbody>
<actuator>
<position joint="cx" kp="5000"/><position joint="cy" kp="5000"/><position joint="cz" kp="5000"/>
<motor joint="left" ctrlrange="0 {}"/>
<motor joint="right" ctrlrange="0 {}"/>
</actuator></mujoco>)",
      o.dt, friction, assets, object, vec(T.translation()), q.w(), q.x(), q.y(), q.z(),
      base - g.palm.z() / 2, vec(g.palm / 2), fingers, g.max_force / 2, g.max_force / 2);

  // MuJoCo prints its warnings; they belong in our log.
  static const bool routed = [] {
    mju_user_warning = [](const char* message) { spdlog::debug("MuJoCo: {}", message); };
    return true;
  }();
  (void)routed;
  Loaded l;
  l.vfs = new mjVFS;
  mj_defaultVFS(l.vfs);
  auto add = [&](const std::string& name, const std::string& bytes) {
    if (mj_makeEmptyFileVFS(l.vfs, name.c_str(), static_cast<int>(bytes.size())) != 0)
      throw core::IoError("MuJoCo: cannot hold " + name + " in its virtual file system");
    std::memcpy(l.vfs->filedata[l.vfs->nfile - 1], bytes.data(), bytes.size());
  };
  add("lift.xml", xml);
  for (std::size_t i = 0; i < impl_->stl.size(); ++i) add(fmt::format("p{}.stl", i), impl_->stl[i]);
  char error[1000] = "";
  l.model = mj_loadXML("lift.xml", l.vfs, error, sizeof(error));
  if (!l.model) throw core::IoError(std::string("MuJoCo refused the lift model: ") + error);
  l.data = mj_makeData(l.model);
  mjModel* m = l.model;
  mjData* d = l.data;
  const int object_body = mj_name2id(m, mjOBJ_BODY, "object"),
            palm_body = mj_name2id(m, mjOBJ_BODY, "palm"),
            carriage = mj_name2id(m, mjOBJ_BODY, "carriage");
  auto in_gripper = [&] {  // T_palm_object
    geometry::Pose Tw_o = geometry::Pose::Identity(), Tw_p = geometry::Pose::Identity();
    Tw_o.linear() =
        Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * object_body);
    Tw_o.translation() = Eigen::Map<const Vector3d>(d->xpos + 3 * object_body);
    Tw_p.linear() =
        Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * palm_body);
    Tw_p.translation() = Eigen::Map<const Vector3d>(d->xpos + 3 * palm_body);
    return geometry::Pose(Tw_p.inverse() * Tw_o);
  };
  // Contacts between the object and the gripper: the deepest penetration, and how many.
  auto touching = [&](double* deepest) {
    int n = 0;
    *deepest = 0;
    for (int i = 0; i < d->ncon; ++i) {
      const int b1 = m->geom_bodyid[d->contact[i].geom1], b2 = m->geom_bodyid[d->contact[i].geom2];
      if ((b1 == object_body) == (b2 == object_body)) continue;
      ++n;
      *deepest = std::min(*deepest, static_cast<double>(d->contact[i].dist));
    }
    return n;
  };
  LiftResult r;
  mj_forward(m, d);
  double deepest = 0;
  touching(&deepest);
  if (deepest < -0.002) {
    r.outcome = "collision";
    return r;
  }
  const Vector3d approach = T.linear().col(2), side = T.linear().col(1);
  const double mass = m->body_subtreemass[carriage];
  auto step_for = [&](double seconds, const std::function<Vector3d(double)>& target) {
    const int steps = static_cast<int>(std::round(seconds / o.dt));
    for (int s = 0; s < steps; ++s) {
      const Vector3d x = target((s + 1.0) / steps);
      for (int k = 0; k < 3; ++k) {
        d->ctrl[k] = x[k];
        d->qfrc_applied[m->jnt_dofadr[k + 1]] = -mass * m->opt.gravity[k];  // carriage: dofs 6-8
      }
      // Each finger pushes with half the force limit whatever the width: a position servo's
      // force fades with the travel left, so it squeezed thin parts with a few newtons and
      // never reached those under 7 mm within the closing time.
      d->ctrl[3] = d->ctrl[4] = g.max_force / 2;
      mj_step(m, d);
    }
  };
  const Vector3d still = Vector3d::Zero();
  step_for(o.close_time, [&](double) { return still; });
  if (touching(&deepest) == 0) {
    r.outcome = "empty";
    return r;
  }
  const geometry::Pose held = in_gripper();
  for (int k = 0; k < 3; ++k) m->opt.gravity[k] = 9.81 * approach[k];
  step_for(o.lift_time, [&](double t) { return Vector3d(-o.lift * t * approach); });
  const Vector3d up = -o.lift * approach;
  step_for(o.shake_time, [&](double t) {
    return Vector3d(up +
                    o.shake_amplitude * std::sin(2 * M_PI * o.shake_hz * o.shake_time * t) * side);
  });
  step_for(o.hold_time, [&](double) { return up; });
  // MuJoCo resets a diverged simulation and goes on: such a trial says nothing.
  if (d->warning[mjWARN_BADQACC].number > 0) {
    r.outcome = "diverged";
    return r;
  }
  const geometry::Pose end = in_gripper();
  r.shift = (end.translation() - held.translation()).norm();
  r.turn_deg = geometry::rotation_angle_between(end.linear(), held.linear()) * 180 / M_PI;
  r.stable = r.shift <= o.max_shift && r.turn_deg <= o.max_turn_deg;
  r.outcome = r.stable ? "held" : r.shift > 0.05 ? "dropped" : "slipped";
  return r;
}

namespace {

// The antipodal test on the closing line through `centre` along x.
AntipodalResult antipodal_line(const geometry::Mesh& mesh, const std::vector<std::size_t>& faces,
                               const Vector3d& centre, const Vector3d& x,
                               const grasp::Gripper& gripper, double friction) {
  AntipodalResult r;
  // Each finger, from its open position, moves inward along the closing line.
  Vector3d contact[2], normal[2];
  for (int s = 0; s < 2; ++s) {
    const double sign = s == 0 ? -1 : 1;
    const Vector3d start = centre + sign * gripper.max_opening / 2 * x, dir = -sign * x;
    std::size_t face = 0;
    const double t = geometry::first_hit(mesh, faces, start, dir, &face);
    if (t < 0 || t > gripper.max_opening) {
      r.outcome = "missed";
      return r;
    }
    contact[s] = start + t * dir;
    normal[s] = geometry::face_normal(mesh, face);
  }
  r.width = (contact[1] - contact[0]).norm();
  const double cone = std::atan(friction);
  const Vector3d line = (contact[1] - contact[0]).normalized();
  // The outward normal at each contact must point back along the line, towards its finger.
  const bool in0 = std::acos(std::clamp(normal[0].dot(-line), -1.0, 1.0)) <= cone,
             in1 = std::acos(std::clamp(normal[1].dot(line), -1.0, 1.0)) <= cone;
  r.stable = in0 && in1;
  r.outcome = r.stable ? "antipodal" : "outside cones";
  return r;
}

}  // namespace

AntipodalResult antipodal(const geometry::Mesh& mesh, const geometry::Pose& T,
                          const grasp::Gripper& gripper, double friction) {
  // Five closing lines across the pads' depth: the first antipodal one, else the last seen
  // that met the object, else "missed".
  const Vector3d x = T.linear().col(0), z = T.linear().col(2);
  // Only faces that reach into the lines' box (gripper frame) can stop them: the same hits as
  // casting against every face, at a fraction of the cost.
  const geometry::Pose Ti = T.inverse();
  const double e = 1e-6;
  const Eigen::AlignedBox3d lines(
      Vector3d(-gripper.max_opening / 2 - e, -e, -gripper.pad_depth / 2 - e),
      Vector3d(gripper.max_opening / 2 + e, e, gripper.pad_depth / 2 + e));
  std::vector<Vector3d> local(mesh.vertices.size());
  for (std::size_t i = 0; i < local.size(); ++i) local[i] = Ti * mesh.vertices[i];
  std::vector<std::size_t> faces;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) box.extend(local[mesh.faces[f][k]]);
    if (box.intersects(lines)) faces.push_back(f);
  }
  AntipodalResult best;
  best.outcome = "missed";
  for (int k = 0; k < 5; ++k) {
    const double depth = gripper.pad_depth * (k / 4.0 - 0.5);
    const AntipodalResult r =
        antipodal_line(mesh, faces, T.translation() + depth * z, x, gripper, friction);
    if (r.stable) return r;
    if (r.outcome != "missed") best = r;
  }
  return best;
}

std::vector<StabilityLabel> label_candidates(const geometry::Mesh& mesh,
                                             const grasp::Gripper& gripper, int count,
                                             core::Rng& rng, const LiftOptions& lift,
                                             const CandidateOptions& c) {
  if (c.offsets.empty() || c.rolls < 1)
    throw core::InputError("stability candidates", "offsets / rolls", "at least one of each");
  if (c.repeats < 0) throw core::InputError("stability candidates", "repeats", "at least 0");
  if (!(c.jitter > 0)) throw core::InputError("stability candidates", "jitter", "above 0 m");
  const LiftTrial trial(mesh, gripper, lift);
  const auto samples = geometry::sample_surface(mesh, static_cast<std::size_t>(count), rng);
  std::vector<StabilityLabel> out;
  for (int i = 0; i < count; ++i) {
    StabilityLabel l;
    l.grasp.point = samples.points[i];
    l.grasp.normal = samples.normals[i];
    l.grasp.roll = grasp::candidate_roll(rng.uniform_int(0, c.rolls - 1), c.rolls) +
                   M_PI * rng.uniform_int(0, 1);
    l.grasp.offset = c.offsets[static_cast<std::size_t>(
        rng.uniform_int(0, static_cast<int>(c.offsets.size()) - 1))];
    l.T_object_gripper = grasp::gripper_pose(l.grasp);
    l.lift = trial.run(l.T_object_gripper);
    if (c.repeats > 0) {
      core::Rng jitter = rng.derive("repeat/" + std::to_string(i));
      int held = l.lift.stable;
      for (int k = 0; k < c.repeats; ++k) {
        geometry::Pose T = l.T_object_gripper;
        T.translation() += Eigen::Vector3d(jitter.normal(0, c.jitter), jitter.normal(0, c.jitter),
                                           jitter.normal(0, c.jitter));
        held += trial.run(T).stable;
      }
      l.held_share = static_cast<double>(held) / (c.repeats + 1);
    }
    l.analytic = antipodal(mesh, l.T_object_gripper, gripper, c.friction);
    out.push_back(std::move(l));
  }
  return out;
}

std::vector<StabilityLabel> label_object(const geometry::Mesh& mesh, const grasp::Gripper& gripper,
                                         int count, std::uint64_t seed, const std::string& name,
                                         const CandidateOptions& candidates) {
  core::Rng rng = core::Rng(seed).derive("stability/" + name);
  return label_candidates(mesh, gripper, count, rng, {}, candidates);
}

nlohmann::json to_json(const StabilityLabel& l) {
  nlohmann::json j{{"grasp", grasp::to_json(l.grasp)},
                   {"T_object_gripper", geometry::pose_to_json(l.T_object_gripper)},
                   {"stable", l.lift.stable},
                   {"outcome", l.lift.outcome},
                   {"shift", l.lift.shift},
                   {"turn_deg", l.lift.turn_deg},
                   {"antipodal", l.analytic.stable},
                   {"antipodal_outcome", l.analytic.outcome},
                   {"width", l.analytic.width}};
  if (l.held_share) j["held_share"] = *l.held_share;
  return j;
}

}  // namespace tograsp::sim
