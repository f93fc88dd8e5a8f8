#pragma once
// Outside meshes (ShapeNet OBJ, ModelNet OFF, YCB OBJ, ...) brought into a category's
// canonical frame. Alignment (docs/objects.md): principal axes of area-weighted surface
// samples, then per-category sign rules — bottle: longest axis = z, narrower end up; knife:
// longest = x towards the thinner end (the blade), thinnest = z, +y towards the thicker blade
// side (the spine); spoon: longest = x towards the wider end (the bowl), thinnest = z towards
// the side the bowl opens to. Other categories: principal axes only.
#include <Eigen/Geometry>
#include <filesystem>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

struct Imported {
  geometry::Mesh mesh;               // canonical frame, bounding-box centre at the origin
  Eigen::Affine3d T_canonical_file;  // maps file coordinates (before scale) to canonical
};

// The rotation R_canonical_file for a mesh in metres; throws InputError if it has no area.
Eigen::Matrix3d canonical_rotation(const geometry::Mesh& mesh, const Category& category);

// Loads, scales, aligns and centres `file`. Throws InputError naming the file (see load_mesh)
// or, when the longest extent falls outside [min/2, 2*max] of the category's length range,
// naming --scale.
Imported import_mesh(const std::filesystem::path& file, const Category& category,
                     const geometry::MeshLoadOptions& options);

}  // namespace tograsp::objects
