#include "tograsp/mine/evaluate.hpp"

#include <fmt/format.h>

#include <map>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/dataset/mined.hpp"
#include "tograsp/geometry/distance_field.hpp"
#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/eigengrasp.hpp"
#include "tograsp/mine/settle.hpp"
#include "tograsp/objects/library.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;
using core::InputError;
using Eigen::Vector3d;
using nlohmann::json;

namespace {

// T_camera_<x> from the ground truth's p_<x> and W_<x> (rows).
geometry::Pose truth_pose(const json& r, const std::string& x, const std::string& where) {
  try {
    Eigen::Matrix3d w;
    Vector3d p;
    for (int i = 0; i < 3; ++i) {
      p[i] = r.at("p_" + x).at(i).get<double>();
      for (int j = 0; j < 3; ++j) w(i, j) = r.at("W_" + x).at(i).at(j).get<double>();
    }
    return geometry::make_pose(w, p);
  } catch (const json::exception&) {
    throw InputError(where, "p_" + x + ", W_" + x, "a position and a 3 x 3 rotation");
  }
}

double angle(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

GraspError grasp_error(const grasp::SurfaceGrasp& m, const Vector3d& mx,
                       const grasp::SurfaceGrasp& t, const Vector3d& tx,
                       const geometry::Symmetry& sym) {
  // The symmetry transform nearest in contact position: for an axial object the rotation
  // about the axis that gives the mined contact the true one's azimuth; for a mirror, the
  // mirror or not.
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  const int a = sym.axis;
  if (sym.kind == geometry::Symmetry::Kind::kAxial) {
    const int i = (a + 1) % 3, j = (a + 2) % 3;
    const double phi = std::atan2(t.point[j], t.point[i]) - std::atan2(m.point[j], m.point[i]);
    S = geometry::axis_rotation(a, phi);
  } else {
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(a, a) = -1;
    if ((F * m.point - t.point).norm() < (m.point - t.point).norm()) S = F;
  }
  const Vector3d n = t.normal.normalized();
  auto in_plane = [&](const Vector3d& v) { return Vector3d(v - v.dot(n) * n); };
  GraspError e;
  e.position = (S * m.point - t.point).norm();
  e.normal = angle(S * m.normal, t.normal);
  e.roll = angle(in_plane(S * mx), in_plane(tx));
  e.offset = std::abs(m.offset - t.offset);
  return e;
}

std::vector<PairEvaluation> evaluate_mining(const fs::path& mined_dir, const fs::path& truth,
                                            const fs::path& library,
                                            const objects::CategoryRegistry& reg,
                                            const grasp::Rules& rules) {
  std::map<std::string, dataset::MinedRecord> mined;  // by image
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      const fs::path f = mined_dir / "grasps" / c.name / (t + ".jsonl");
      if (!fs::exists(f))
        throw InputError(f.string(), "", "the mined grasps of a complete 'tograsp mine' run");
      for (auto& r : dataset::read_mined_records(f)) mined[r.image] = std::move(r);
    }
  }
  const auto lib = objects::Library::open(library);
  const hand::HandModel hand(grasp::builtin_hand_config().hand_length);
  struct Truth {
    geometry::Mesh mesh;
    Eigen::Vector3d lo, hi;
  };
  std::map<std::string, Truth> meshes;
  auto true_mesh = [&](const std::string& category, const std::string& id) -> const Truth& {
    const std::string key = category + "/" + id;
    auto it = meshes.find(key);
    if (it != meshes.end()) return it->second;
    for (const auto& e : lib.entries(category)) {
      if (e.id != id) continue;
      Truth t{lib.load(e).mesh, {}, {}};
      const auto b = geometry::bounds(t.mesh);
      t.lo = b.min(), t.hi = b.max();
      return meshes.emplace(key, std::move(t)).first->second;
    }
    throw InputError(library.string(), "mesh " + key, "the ground truth's mesh in the library");
  };
  // Faces on the task's part and region: the rule's part and region terms at the face centre.
  auto on_part = [&](const objects::Category& c, const std::string& task, const Truth& t,
                     std::size_t face, const Vector3d& p) {
    const auto& rule = rules.get(c, task);
    const int part = t.mesh.has_parts() ? t.mesh.face_parts[face] : -1;
    return rule.allows(part, p, t.lo, t.hi);
  };
  std::vector<PairEvaluation> rows;
  std::map<std::pair<std::string, std::string>, std::size_t> row_of;
  for (const auto& c : reg.all()) {
    for (const auto& t : c.tasks) {
      row_of[{c.name, t}] = rows.size();
      rows.push_back({c.name, t});
    }
  }
  std::map<std::string, double> part_area;  // per mesh and task, cached
  const auto records = core::read_jsonl(truth);
  if (records.empty()) throw InputError(truth.string(), "", "at least one ground-truth record");
  for (std::size_t i = 0; i < records.size(); ++i) {
    const json& r = records[i];
    const std::string where = truth.string() + ":" + std::to_string(i + 1);
    const std::string category = r.value("category", ""), task = r.value("task", ""),
                      id = r.value("mesh_id", "");
    const auto row = row_of.find({category, task});
    if (row == row_of.end())
      throw InputError(where, "category/task", "a task of the record's category");
    PairEvaluation& e = rows[row->second];
    const auto& cat = reg.get(category, where);
    const Truth& tm = true_mesh(category, id);
    ++e.images;
    const std::string area_key = category + "/" + id + "/" + task;
    if (!part_area.count(area_key)) {
      double on = 0, all = 0;
      for (std::size_t f = 0; f < tm.mesh.faces.size(); ++f) {
        const auto& tri = tm.mesh.faces[f];
        const Vector3d centre =
            (tm.mesh.vertices[tri[0]] + tm.mesh.vertices[tri[1]] + tm.mesh.vertices[tri[2]]) / 3;
        const double a = geometry::face_area(tm.mesh, f);
        all += a;
        if (on_part(cat, task, tm, f, centre)) on += a;
      }
      part_area[area_key] = all > 0 ? on / all : 0;
    }
    e.part_area += part_area[area_key];
    const auto m = mined.find(r.value("image", ""));
    if (m == mined.end()) continue;
    ++e.mined;
    if (m->second.category != category) {
      ++e.wrong_category;
      continue;
    }
    const grasp::SurfaceGrasp& g = *m->second.grasp;
    const geometry::Pose& T_mined = *m->second.T_object_hand;
    const geometry::Pose T_true =
        object_frame(truth_pose(r, "O", where), truth_pose(r, "H", where));
    const grasp::SurfaceGrasp gt = grasp::surface_grasp(hand, tm.mesh, T_true);
    std::size_t face = 0;
    const Vector3d q = geometry::nearest_surface_point(tm.mesh, g.point, &face);
    e.on_part += on_part(cat, task, tm, face, q);
    const GraspError err =
        grasp_error(g, T_mined.linear().col(0), gt, T_true.linear().col(0), cat.symmetry);
    e.position_mm += err.position * 1000;
    e.normal_deg += err.normal * 180 / M_PI;
    e.roll_deg += err.roll * 180 / M_PI;
    e.offset_mm += err.offset * 1000;
  }
  PairEvaluation all{"all", "all"};
  for (auto& e : rows) {
    all.images += e.images, all.mined += e.mined, all.wrong_category += e.wrong_category;
    all.on_part += e.on_part, all.part_area += e.part_area;
    all.position_mm += e.position_mm, all.normal_deg += e.normal_deg;
    all.roll_deg += e.roll_deg, all.offset_mm += e.offset_mm;
  }
  rows.push_back(all);
  for (auto& e : rows) {
    const double right = std::max(1, e.mined - e.wrong_category);
    e.part_area /= std::max(1, e.images);
    e.position_mm /= right, e.normal_deg /= right, e.roll_deg /= right, e.offset_mm /= right;
  }
  return rows;
}

std::string evaluation_markdown(const std::vector<PairEvaluation>& rows) {
  std::string md =
      "| category | task | images | mined | wrong category | contact on task part | chance "
      "(part area) | contact error (mm) | normal error (deg) | roll error (deg) | offset error "
      "(mm) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : rows) {
    const bool any = e.mined > e.wrong_category;
    auto num = [&](double v) { return any ? fmt::format("{:.1f}", v) : std::string("-"); };
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.0f} % | {} | {} | {} | {} |\n",
                      e.category, e.task, e.images, e.mined, e.wrong_category,
                      e.mined ? fmt::format("{:.0f} % ({})", 100.0 * e.on_part / e.mined, e.on_part)
                              : std::string("-"),
                      100 * e.part_area, num(e.position_mm), num(e.normal_deg), num(e.roll_deg),
                      num(e.offset_mm));
  }
  return md;
}

}  // namespace tograsp::mine
