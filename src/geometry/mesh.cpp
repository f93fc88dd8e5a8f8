#include "tograsp/geometry/mesh.hpp"

#include <algorithm>
#include <unordered_map>

#include "tograsp/core/error.hpp"

namespace tograsp::geometry {

using core::InputError;

Eigen::AlignedBox3d bounds(const Mesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

double face_area(const Mesh& mesh, std::size_t f) {
  const auto& t = mesh.faces[f];
  const auto& a = mesh.vertices[t[0]];
  return 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
}

Eigen::Vector3d face_normal(const Mesh& mesh, std::size_t f) {
  const auto& t = mesh.faces[f];
  const auto& a = mesh.vertices[t[0]];
  return (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).normalized();
}

double surface_area(const Mesh& mesh) {
  double s = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) s += face_area(mesh, f);
  return s;
}

double volume(const Mesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.faces) {
    v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return v / 6.0;
}

namespace {
double degenerate_area(const Mesh& mesh) {
  const double diag = bounds(mesh).sizes().norm();
  return 1e-12 * diag * diag;
}
}  // namespace

void validate(const Mesh& mesh, const std::string& where) {
  if (mesh.faces.empty()) throw InputError(where, "faces", "at least one triangle");
  const int nv = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < nv; ++i) {
    if (!mesh.vertices[i].allFinite()) {
      throw InputError(where, "vertex " + std::to_string(i), "finite coordinates");
    }
  }
  const double min_area = degenerate_area(mesh);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= nv) {
        throw InputError(where, "face " + std::to_string(f),
                         "vertex indices in [0, " + std::to_string(nv) + ")");
      }
    }
    if (face_area(mesh, f) <= min_area) {
      throw InputError(where, "face " + std::to_string(f),
                       "a non-zero area (use --repair to drop degenerate faces)");
    }
  }
  if (mesh.has_parts()) {
    if (mesh.face_parts.size() != mesh.faces.size()) {
      throw InputError(where, "part labels", std::to_string(mesh.faces.size()) + " (one per face)");
    }
    for (std::size_t f = 0; f < mesh.face_parts.size(); ++f) {
      const int p = mesh.face_parts[f];
      if (p < 0 || p >= static_cast<int>(mesh.part_names.size())) {
        throw InputError(
            where, "part label of face " + std::to_string(f),
            "an index into the " + std::to_string(mesh.part_names.size()) + " part names");
      }
    }
  }
}

std::size_t remove_degenerate_faces(Mesh& mesh) {
  const double min_area = degenerate_area(mesh);
  const int nv = static_cast<int>(mesh.vertices.size());
  Mesh out;
  out.part_names = mesh.part_names;
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    if ((t.array() < 0).any() || (t.array() >= nv).any()) continue;
    if (!(face_area(mesh, f) > min_area)) continue;
    Eigen::Vector3i nt;
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) {
        remap[t[k]] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[t[k]]);
      }
      nt[k] = remap[t[k]];
    }
    out.faces.push_back(nt);
    if (mesh.has_parts()) out.face_parts.push_back(mesh.face_parts[f]);
  }
  const std::size_t removed = mesh.faces.size() - out.faces.size();
  mesh = std::move(out);
  return removed;
}

bool is_watertight(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, int> directed;
  auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  };
  for (const auto& t : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (++directed[key(t[k], t[(k + 1) % 3])] > 1) return false;
    }
  }
  for (const auto& [k, count] : directed) {
    const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    if (!directed.count(key(b, a))) return false;
  }
  return !mesh.faces.empty();
}

void transform(Mesh& mesh, const Eigen::Affine3d& t) {
  for (auto& v : mesh.vertices) v = t * v;
  if (t.linear().determinant() < 0) {
    for (auto& f : mesh.faces) std::swap(f[1], f[2]);
  }
}

}  // namespace tograsp::geometry
