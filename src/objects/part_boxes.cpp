#include "tograsp/objects/part_boxes.hpp"

#include <algorithm>

#include "tograsp/core/error.hpp"

namespace tograsp::objects {

using core::InputError;
using Eigen::Vector3d;

void label_parts(geometry::Mesh& mesh, const objects::Category& category,
                 const std::vector<PartBox>& boxes, const std::string& rest,
                 const std::string& where) {
  auto index = [&](const std::string& part) {
    const auto it = std::find(category.parts.begin(), category.parts.end(), part);
    if (it == category.parts.end())
      throw InputError(where, "part " + part, "a part of the " + category.name + " category");
    return static_cast<int>(it - category.parts.begin());
  };
  const int fallback = index(rest);
  std::vector<int> box_part;
  for (const auto& b : boxes) {
    if (b.axis < 0 || b.axis > 2 || !(b.from <= b.to))
      throw InputError(where, "part " + b.part, "an axis x, y or z and from <= to");
    box_part.push_back(index(b.part));
  }
  const auto bb = geometry::bounds(mesh);
  mesh.part_names = category.parts;
  mesh.face_parts.assign(mesh.faces.size(), fallback);
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Vector3d c = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const int a = boxes[k].axis;
      const double frac = (c[a] - bb.min()[a]) / std::max(1e-12, bb.sizes()[a]);
      if (frac >= boxes[k].from - 1e-9 && frac <= boxes[k].to + 1e-9) {
        mesh.face_parts[f] = box_part[k];
        break;
      }
    }
  }
}

}  // namespace tograsp::objects
