#pragma once
// Part labels for an imported mesh from boxes along its axes (bench tog --ycb-parts).
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

// Part labels for a mesh without them: `boxes` gives, per category part, the range of the
// bounding box (fractions along an axis) its faces' centroids fall in; the first match wins and
// unmatched faces take the part `rest`. Throws InputError naming `where` for unknown parts.
struct PartBox {
  std::string part;
  int axis = 0;
  double from = 0, to = 1;
};
void label_parts(geometry::Mesh& mesh, const objects::Category& category,
                 const std::vector<PartBox>& boxes, const std::string& rest,
                 const std::string& where);

}  // namespace tograsp::objects
