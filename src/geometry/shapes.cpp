#include "tograsp/geometry/shapes.hpp"

#include <cmath>

#include "tograsp/core/error.hpp"

namespace tograsp::geometry {

using Eigen::Vector3d;

Mesh capsule_mesh(const Vector3d& a, const Vector3d& b, double r, int segments, int rings) {
  if (!(r > 0)) throw core::InputError("capsule", "radius", "a positive value");
  const Vector3d axis = (b - a).norm() > 1e-12 ? Vector3d((b - a).normalized()) : Vector3d::UnitZ();
  const Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  Mesh m;
  // Rings from the pole at a to the pole at b: the first hemisphere, then the second.
  m.vertices.push_back(a - r * axis);
  std::vector<int> ring_start;
  for (int half = 0; half < 2; ++half) {
    // A sphere (a == b) shares the equator between its halves: the second starts above it.
    const int first = half == 0 || (b - a).norm() <= 1e-12 ? 1 : 0;
    for (int i = first; i < (half == 0 ? rings + 1 : rings); ++i) {
      const double phi =
          M_PI / 2 *
          (half == 0 ? static_cast<double>(i) / rings - 1.0 : static_cast<double>(i) / rings);
      const Vector3d c = (half == 0 ? a : b) + r * std::sin(phi) * axis;
      ring_start.push_back(static_cast<int>(m.vertices.size()));
      for (int j = 0; j < segments; ++j) {
        const double t = 2 * M_PI * j / segments;
        m.vertices.push_back(c + r * std::cos(phi) * (std::cos(t) * u + std::sin(t) * v));
      }
    }
  }
  m.vertices.push_back(b + r * axis);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int ring, int j) { return ring_start[ring] + (j % segments); };
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(0, at(0, j + 1), at(0, j));
  for (std::size_t i = 0; i + 1 < ring_start.size(); ++i) {
    const int ri = static_cast<int>(i);
    for (int j = 0; j < segments; ++j) {
      m.faces.emplace_back(at(ri, j), at(ri, j + 1), at(ri + 1, j + 1));
      m.faces.emplace_back(at(ri, j), at(ri + 1, j + 1), at(ri + 1, j));
    }
  }
  const int last = static_cast<int>(ring_start.size()) - 1;
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(top, at(last, j), at(last, j + 1));
  if (volume(m) < 0) {
    for (auto& f : m.faces) std::swap(f[1], f[2]);
  }
  return m;
}

Mesh box_mesh(const Vector3d& centre, const Vector3d& half) {
  if (!(half.minCoeff() > 0)) throw core::InputError("box", "half extents", "positive values");
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(centre + Vector3d(i & 1 ? half.x() : -half.x(),
                                           i & 2 ? half.y() : -half.y(),
                                           i & 4 ? half.z() : -half.z()));
  // Two triangles a side, counter-clockwise seen from outside (corner bits: x 1, y 2, z 4).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

void append(Mesh& into, const Mesh& part, int label) {
  const int base = static_cast<int>(into.vertices.size());
  into.vertices.insert(into.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& f : part.faces) into.faces.push_back(f + Eigen::Vector3i::Constant(base));
  into.face_parts.resize(into.faces.size(), label);
}

}  // namespace tograsp::geometry
