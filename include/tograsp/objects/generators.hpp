#pragma once
// Procedural objects with part labels, in the category's canonical frame (configs/
// categories.yaml), origin at the bounding-box centre. Every mesh is a closed loft: rings of
// points along the object's long axis joined by quads and closed by two fans, so it is
// watertight by construction. Size ranges and shape styles are documented in docs/objects.md.
#include <nlohmann/json.hpp>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/mesh.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

struct Generated {
  geometry::Mesh mesh;    // part_names = the category's parts
  nlohmann::json params;  // the sampled shape parameters (metres, style names)
};

// True for the categories that have a generator (bottle, knife, spoon).
bool has_generator(const std::string& category);

// One random instance; its overall length is drawn from the category's length range.
// Throws InputError if the category has no generator or lacks a part the generator labels.
Generated generate_object(const Category& category, core::Rng& rng);

}  // namespace tograsp::objects
