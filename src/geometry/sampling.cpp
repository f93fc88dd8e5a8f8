#include "tograsp/geometry/sampling.hpp"

#include <algorithm>
#include <cmath>

#include "tograsp/core/error.hpp"

namespace tograsp::geometry {

SurfaceSamples sample_surface(const Mesh& mesh, std::size_t count, core::Rng& rng) {
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) cumulative[f] = total += face_area(mesh, f);
  if (!(total > 0)) throw core::InputError("mesh", "surface", "a positive area to sample");
  SurfaceSamples out;
  out.points.reserve(count);
  out.normals.reserve(count);
  out.faces.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double r = rng.uniform() * total;
    const auto f = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
        static_cast<std::ptrdiff_t>(mesh.faces.size()) - 1));
    const double su = std::sqrt(rng.uniform()), v = rng.uniform();
    const auto& t = mesh.faces[f];
    out.points.push_back((1 - su) * mesh.vertices[t[0]] + su * (1 - v) * mesh.vertices[t[1]] +
                         su * v * mesh.vertices[t[2]]);
    out.normals.push_back(face_normal(mesh, f));
    out.faces.push_back(static_cast<int>(f));
  }
  return out;
}

}  // namespace tograsp::geometry
