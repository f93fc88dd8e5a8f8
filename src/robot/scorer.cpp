#include "tograsp/robot/scorer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp/nets/tog.hpp"

namespace tograsp::robot {

namespace fs = std::filesystem;
using core::InputError;
using Eigen::Vector3d;

ObjectGrid object_grid(const Segmentation& seg) {
  if (seg.points.empty()) throw InputError("object grid", "points", "a segmented object");
  ObjectGrid o;
  const geometry::Pose T_object_camera = seg.T_camera_object.inverse();
  // Across the view (the plane perpendicular to the mean ray), in the points' principal axes.
  Vector3d ray = Vector3d::Zero();
  for (const auto& p : seg.points) ray += p.normalized();
  ray.normalize();
  const Vector3d u = ray.unitOrthogonal(), v = ray.cross(u);
  std::vector<Eigen::Vector2d> flat;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : seg.points) flat.emplace_back(p.dot(u), p.dot(v)), mean += flat.back();
  mean /= static_cast<double>(flat.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& q : flat) cov += (q - mean) * (q - mean).transpose();
  const Eigen::Matrix2d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors();
  // Each slice along the major axis is taken as an elliptic section as deep as it is wide: the
  // ray behind a point at offset m from the slice's centre crosses 2 sqrt(h^2 - m^2) of it.
  double lo = 1e9, hi = -1e9;
  for (const auto& q : flat)
    lo = std::min(lo, q.dot(axes.col(1))), hi = std::max(hi, q.dot(axes.col(1)));
  const double slice = std::max(0.005, (hi - lo) / 30);
  const int slices = static_cast<int>((hi - lo) / slice) + 1;
  std::vector<double> a(static_cast<std::size_t>(slices), 1e9),
      b(static_cast<std::size_t>(slices), -1e9);
  std::vector<int> slice_of(flat.size());
  for (std::size_t i = 0; i < flat.size(); ++i) {
    const int k = std::min(slices - 1, static_cast<int>((flat[i].dot(axes.col(1)) - lo) / slice));
    slice_of[i] = k;
    const double m = flat[i].dot(axes.col(0));
    a[static_cast<std::size_t>(k)] = std::min(a[static_cast<std::size_t>(k)], m);
    b[static_cast<std::size_t>(k)] = std::max(b[static_cast<std::size_t>(k)], m);
  }
  const double step = std::max(1e-3, (hi - lo) / 100);
  std::vector<Vector3d> filled;
  for (std::size_t i = 0; i < seg.points.size(); ++i) {
    const Vector3d& p = seg.points[i];
    o.points.push_back(T_object_camera * p);
    o.normals.push_back(T_object_camera.linear() * seg.normals[i]);
    filled.push_back(o.points.back());
    const auto k = static_cast<std::size_t>(slice_of[i]);
    const double h = (b[k] - a[k]) / 2, m = flat[i].dot(axes.col(0)) - (a[k] + b[k]) / 2;
    const double depth = 2 * std::sqrt(std::max(0.0, h * h - m * m));
    const Vector3d dir = p.normalized();
    for (double t = step; t <= depth; t += step) {
      const Vector3d q = p + t * dir;
      if (seg.has_table && seg.table.head<3>().dot(q) + seg.table[3] < seg.rest_height) break;
      filled.push_back(T_object_camera * q);
    }
  }
  Eigen::AlignedBox3d box;
  for (const auto& p : filled) box.extend(p);
  o.grid = geometry::voxelize_points(filled, geometry::fit_frame(box));
  return o;
}

TogModels load_tog_models(const fs::path& models, const grasp::Gripper& gripper,
                          const std::string& togt_name) {
  const std::string togs_name = gripper.folder("togs");
  auto togt = std::make_shared<const nets::TogModel>(models / togt_name);
  auto togs = std::make_shared<const nets::TogModel>(models / togs_name);
  if (togt->kind() != nets::TogKind::kTask || togs->kind() != nets::TogKind::kStability)
    throw InputError(models.string(), togt_name + "/, " + togs_name + "/",
                     "a TOG-T and a TOG-S model");
  gripper.check_same(togs->gripper(), (models / togs_name).string());
  return {togt, togs};
}

CategoryScorer tog_scorer(const fs::path& models, const std::string& category,
                          const std::string& task, const grasp::Gripper& gripper,
                          const std::string& togt_name) {
  const TogModels m = load_tog_models(models, gripper, togt_name);
  const auto togt = m.togt, togs = m.togs;
  const int t = togt->task_index(category, task);
  const Scorer score = [togt, togs, t](const geometry::VoxelGrid& grid,
                                       const std::vector<grasp::SurfaceGrasp>& grasps,
                                       std::vector<float>& task, std::vector<float>& stability) {
    // The gripper turned by pi about its approach is the same gripper; the networks see two
    // rolls. TOG-S: the mean of both.
    std::vector<nets::GraspFeatures> g;
    g.reserve(2 * grasps.size());
    for (auto s : grasps) {
      g.push_back(nets::grasp_features(s, grid.frame));
      s.roll += M_PI;
      g.push_back(nets::grasp_features(s, grid.frame));
    }
    const auto both = togs->score(togs->encode(grid), g, -1);
    stability.resize(grasps.size());
    for (std::size_t i = 0; i < grasps.size(); ++i)
      stability[i] = (both[2 * i] + both[2 * i + 1]) / 2;
    // TOG-T learned g from human grasps, whose s is the palm's offset, a few centimetres
    // outside the surface, not a TCP's inside it, and whose roll tells the thumb's side. It
    // judges where and how the gripper closes: each (p, n, omega) at the palm offsets below and
    // both rolls, the best of them (as the regions do).
    const std::vector<double> palm_offsets = {-0.02, 0.0, 0.02};
    const std::size_t per = 2 * palm_offsets.size();
    std::map<std::array<double, 7>, std::size_t> unique;
    std::vector<std::size_t> of(grasps.size());
    std::vector<nets::GraspFeatures> h;
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      const auto& s = grasps[i];
      const std::array<double, 7> key = {s.point.x(),  s.point.y(),  s.point.z(), s.normal.x(),
                                         s.normal.y(), s.normal.z(), s.roll};
      const auto [it, fresh] = unique.emplace(key, unique.size());
      of[i] = it->second;
      if (!fresh) continue;
      grasp::SurfaceGrasp palm = s;
      for (const double turn : {0.0, M_PI})
        for (const double o : palm_offsets) {
          palm.roll = s.roll + turn, palm.offset = o;
          h.push_back(nets::grasp_features(palm, grid.frame));
        }
    }
    const auto p = togt->score(togt->encode(grid), h, t);
    task.resize(grasps.size());
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      const auto first = p.begin() + static_cast<std::ptrdiff_t>(of[i] * per);
      task[i] = *std::max_element(first, first + static_cast<std::ptrdiff_t>(per));
    }
  };
  return {score, togs->positive_weight()};
}

CategoryScorer ScorerCache::scorer(const fs::path& models, const std::string& category,
                                   const std::string& task, const grasp::Gripper& gripper,
                                   const std::string& togt) {
  const std::string key = fmt::format("{}\n{}\n{}\n{}\n{}", models.string(), togt,
                                      gripper.to_json().dump(), category, task);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = scorers_.find(key);
  if (it == scorers_.end()) {
    it = scorers_.emplace(key, tog_scorer(models, category, task, gripper, togt)).first;
    spdlog::info("models loaded for {} / {} ({}/{}, {})", category, task, models.string(), togt,
                 gripper.name);
  }
  return it->second;
}

TogModels ScorerCache::models(const fs::path& models, const grasp::Gripper& gripper,
                              const std::string& togt) {
  const std::string key =
      fmt::format("{}\n{}\n{}", models.string(), togt, gripper.to_json().dump());
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = models_.find(key);
  if (it == models_.end()) it = models_.emplace(key, load_tog_models(models, gripper, togt)).first;
  return it->second;
}

}  // namespace tograsp::robot
