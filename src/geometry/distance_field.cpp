#include "tograsp/geometry/distance_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tograsp/core/error.hpp"

namespace tograsp::geometry {

using Eigen::Vector3d;
using Eigen::Vector3f;
using Eigen::Vector3i;

Vector3d closest_point_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                   const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

DistanceField::DistanceField(const Mesh& mesh, double cell, double margin, std::size_t max_nodes) {
  if (mesh.faces.empty()) throw core::InputError("distance field", "mesh", "at least one face");
  if (!(cell > 0) || !(margin >= 0)) {
    throw core::InputError("distance field", "cell / margin", "a positive cell and margin >= 0");
  }
  const Eigen::AlignedBox3d box = bounds(mesh);
  const Vector3d size = box.sizes() + Vector3d::Constant(2 * margin);
  cell_ = cell;
  while (true) {
    dims_ = (size / cell_).array().ceil().cast<int>() + 1;
    if (static_cast<std::size_t>(dims_.prod()) <= max_nodes) break;
    cell_ *= 1.1;
  }
  origin_ = box.min() - Vector3d::Constant(margin);
  const std::size_t n = static_cast<std::size_t>(dims_.prod());
  std::vector<Vector3f> closest(n);
  std::vector<float> d2(n, std::numeric_limits<float>::infinity());
  face_.assign(n, -1);
  auto position = [&](int x, int y, int z) {
    return Vector3d(origin_ + Vector3d(x, y, z) * cell_);
  };

  // 1. Exact nearest points for the nodes within two cells of each face.
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Vector3d& a = mesh.vertices[mesh.faces[f][0]];
    const Vector3d& b = mesh.vertices[mesh.faces[f][1]];
    const Vector3d& c = mesh.vertices[mesh.faces[f][2]];
    const Vector3d lo = ((a.cwiseMin(b).cwiseMin(c) - origin_) / cell_).array() - 2;
    const Vector3d hi = ((a.cwiseMax(b).cwiseMax(c) - origin_) / cell_).array() + 2;
    const Vector3i l = lo.array().ceil().cast<int>().max(0).matrix();
    const Vector3i h = hi.array().floor().cast<int>().min(dims_.array() - 1).matrix();
    for (int x = l.x(); x <= h.x(); ++x)
      for (int y = l.y(); y <= h.y(); ++y)
        for (int z = l.z(); z <= h.z(); ++z) {
          const Vector3d p = position(x, y, z);
          const Vector3d q = closest_point_on_triangle(p, a, b, c);
          const float dd = static_cast<float>((p - q).squaredNorm());
          const std::size_t i = node(x, y, z);
          if (dd < d2[i]) d2[i] = dd, closest[i] = q.cast<float>(), face_[i] = static_cast<int>(f);
        }
  }
  // 2. Propagate nearest surface points to the rest of the grid: forward and backward raster
  // sweeps, each node trying the nearest points of its already-swept neighbours.
  for (int dir = 1; dir >= -1; dir -= 2) {
    const int x0 = dir > 0 ? 0 : dims_.x() - 1, y0 = dir > 0 ? 0 : dims_.y() - 1,
              z0 = dir > 0 ? 0 : dims_.z() - 1;
    for (int x = x0; x >= 0 && x < dims_.x(); x += dir)
      for (int y = y0; y >= 0 && y < dims_.y(); y += dir)
        for (int z = z0; z >= 0 && z < dims_.z(); z += dir) {
          const std::size_t i = node(x, y, z);
          const Vector3f p = position(x, y, z).cast<float>();
          for (int dx = -1; dx <= 0; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dz = -1; dz <= 1; ++dz) {
                if (dx == 0 && (dy > 0 || (dy == 0 && dz >= 0))) continue;  // not yet swept
                const int nx = x + dir * dx, ny = y + dir * dy, nz = z + dir * dz;
                if (nx < 0 || ny < 0 || nz < 0 || nx >= dims_.x() || ny >= dims_.y() ||
                    nz >= dims_.z())
                  continue;
                const std::size_t j = node(nx, ny, nz);
                if (face_[j] < 0) continue;
                const float dd = (p - closest[j]).squaredNorm();
                if (dd < d2[i]) d2[i] = dd, closest[i] = closest[j], face_[i] = face_[j];
              }
        }
  }
  // 3. Sign: nodes reachable from the border without passing near the surface are outside;
  // near the surface, the side of the nearest face decides.
  const float near = static_cast<float>(0.9 * cell_);
  std::vector<std::uint8_t> outside(n, 0);
  std::vector<std::size_t> stack;
  auto visit = [&](int x, int y, int z) {
    const std::size_t i = node(x, y, z);
    if (outside[i] || std::sqrt(d2[i]) < near) return;
    outside[i] = 1;
    stack.push_back(i);
  };
  for (int x = 0; x < dims_.x(); ++x)
    for (int y = 0; y < dims_.y(); ++y) visit(x, y, 0), visit(x, y, dims_.z() - 1);
  for (int x = 0; x < dims_.x(); ++x)
    for (int z = 0; z < dims_.z(); ++z) visit(x, 0, z), visit(x, dims_.y() - 1, z);
  for (int y = 0; y < dims_.y(); ++y)
    for (int z = 0; z < dims_.z(); ++z) visit(0, y, z), visit(dims_.x() - 1, y, z);
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    const int z = static_cast<int>(i % dims_.z()),
              y = static_cast<int>((i / dims_.z()) % dims_.y()),
              x = static_cast<int>(i / (static_cast<std::size_t>(dims_.z()) * dims_.y()));
    if (x > 0) visit(x - 1, y, z);
    if (x + 1 < dims_.x()) visit(x + 1, y, z);
    if (y > 0) visit(x, y - 1, z);
    if (y + 1 < dims_.y()) visit(x, y + 1, z);
    if (z > 0) visit(x, y, z - 1);
    if (z + 1 < dims_.z()) visit(x, y, z + 1);
  }
  dist_.resize(n);
  for (int x = 0; x < dims_.x(); ++x)
    for (int y = 0; y < dims_.y(); ++y)
      for (int z = 0; z < dims_.z(); ++z) {
        const std::size_t i = node(x, y, z);
        const float d = std::sqrt(d2[i]);
        bool inside;
        if (d >= near) {
          inside = !outside[i];
        } else {
          const Vector3d to_node = position(x, y, z) - closest[i].cast<double>();
          inside = to_node.dot(face_normal(mesh, face_[i])) < 0;
        }
        dist_[i] = inside ? -d : d;
      }
}

double DistanceField::distance(const Vector3d& p, Vector3d* gradient) const {
  const Vector3d g = (p - origin_) / cell_;
  const Vector3d hi = (dims_.array() - 1).cast<double>();
  const Vector3d clamped = g.cwiseMax(Vector3d::Zero()).cwiseMin(hi);
  const double outside = (g - clamped).norm() * cell_;
  Vector3i i0 = clamped.array().floor().cast<int>();
  i0 = i0.cwiseMin(dims_ - Vector3i::Ones() * 2).cwiseMax(Vector3i::Zero());
  const Vector3d t = clamped - i0.cast<double>();
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int e = 0; e < 2; ++e) c[a][b][e] = dist_[node(i0.x() + a, i0.y() + b, i0.z() + e)];
  auto lerp = [](double u, double v, double s) { return u + (v - u) * s; };
  const double c00 = lerp(c[0][0][0], c[1][0][0], t.x()), c01 = lerp(c[0][0][1], c[1][0][1], t.x());
  const double c10 = lerp(c[0][1][0], c[1][1][0], t.x()), c11 = lerp(c[0][1][1], c[1][1][1], t.x());
  const double c0 = lerp(c00, c10, t.y()), c1 = lerp(c01, c11, t.y());
  const double value = lerp(c0, c1, t.z());
  if (gradient) {
    const double gx = lerp(lerp(c[1][0][0] - c[0][0][0], c[1][1][0] - c[0][1][0], t.y()),
                           lerp(c[1][0][1] - c[0][0][1], c[1][1][1] - c[0][1][1], t.y()), t.z());
    const double gy = lerp(c10 - c00, c11 - c01, t.z());
    const double gz = c1 - c0;
    *gradient = Vector3d(gx, gy, gz) / cell_;
    if (outside > 0) *gradient = (g - clamped).normalized();
  }
  return value + outside;
}

int DistanceField::nearest_face(const Vector3d& p) const {
  const Vector3d g = ((p - origin_) / cell_).array().round();
  const Vector3i i = g.cast<int>().cwiseMax(Vector3i::Zero()).cwiseMin(dims_ - Vector3i::Ones());
  return face_[node(i.x(), i.y(), i.z())];
}

Eigen::Vector3d nearest_surface_point(const Mesh& mesh, const Eigen::Vector3d& p,
                                      std::size_t* face) {
  if (mesh.faces.empty())
    throw core::InputError("nearest surface point", "mesh", "at least one face");
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d out = p;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d q =
        closest_point_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    const double d = (q - p).squaredNorm();
    if (d < best) {
      best = d, out = q;
      if (face) *face = f;
    }
  }
  return out;
}

namespace {
// Where the ray origin + t d crosses face f (Moller-Trumbore): t > 0, or -1.
double crossing(const Mesh& mesh, std::size_t f, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& d) {
  const auto& t = mesh.faces[f];
  const Eigen::Vector3d a = mesh.vertices[t[0]], e1 = mesh.vertices[t[1]] - a,
                        e2 = mesh.vertices[t[2]] - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-15) return -1;
  const Eigen::Vector3d s = origin - a;
  const double u = s.dot(h) / det;
  if (u < 0 || u > 1) return -1;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  const double dist = e2.dot(q) / det;
  return dist > 1e-12 ? dist : -1;
}

// The nearest crossing over faces face_at(0), ..., face_at(count - 1).
template <typename FaceAt>
double first_crossing(const Mesh& mesh, std::size_t count, FaceAt face_at,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& d, std::size_t* face) {
  double best = -1;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t f = face_at(i);
    const double dist = crossing(mesh, f, origin, d);
    if (dist > 0 && (best < 0 || dist < best)) {
      best = dist;
      if (face) *face = f;
    }
  }
  return best;
}
}  // namespace

double first_hit(const Mesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& d,
                 std::size_t* face) {
  return first_crossing(
      mesh, mesh.faces.size(), [](std::size_t i) { return i; }, origin, d, face);
}

double first_hit(const Mesh& mesh, const std::vector<std::size_t>& faces,
                 const Eigen::Vector3d& origin, const Eigen::Vector3d& d, std::size_t* face) {
  return first_crossing(
      mesh, faces.size(), [&](std::size_t i) { return faces[i]; }, origin, d, face);
}

}  // namespace tograsp::geometry
