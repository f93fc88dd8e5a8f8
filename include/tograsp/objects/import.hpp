#pragma once
// Outside meshes (ShapeNet OBJ, ModelNet OFF, YCB OBJ, ...) brought into a category's
// canonical frame. Alignment (docs/objects.md): principal axes of area-weighted surface
// samples, then per-category sign rules — bottle: longest axis = z, narrower end up; knife:
// longest = x towards the thinner end (the blade), thinnest = z, +y towards the thicker blade
// side (the spine); spoon: longest = x towards the wider end (the bowl), thinnest = z towards
// the side the bowl opens to. Other categories: principal axes only.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

struct Imported {
  geometry::Mesh mesh;               // canonical frame, bounding-box centre at the origin
  Eigen::Affine3d T_canonical_file;  // maps file coordinates (before scale) to canonical
  // How clearly the sign rule chose the ends: the larger of the two ends' measures (width for
  // bottles and spoons, thickness for knives) over the smaller; 0 without a rule. Near 1, the
  // ends look alike and the frame may be upside down (kUnsureEnds).
  double end_contrast = 0;
};
inline constexpr double kUnsureEnds = 1.15;

// The rotation R_canonical_file for a mesh in metres; throws InputError if it has no area.
// `contrast` receives Imported::end_contrast.
Eigen::Matrix3d canonical_rotation(const geometry::Mesh& mesh, const Category& category,
                                   double* contrast = nullptr);

// Whether a mesh in a category's canonical frame has that category's shape, from measured
// extents (5th-95th percentile of surface samples) along the main axis, across it (y) and
// through it (z). Bottle: 1.3 to 7 times longer than wide, the body (middle 40 %) at least
// 0.4 as thick as wide; knife: 4 times longer than wide; spoon: 3 times longer than wide, one
// end 1.2 times wider than the other; knives and spoons: no end cut into three or more prongs
// (a fork's tines). Scanned knives are too thick at the blade (YCB's: 0.59) to test flatness.
struct CategoryFit {
  bool plausible = true;
  double aspect = 0;     // length / width
  double flatness = 0;   // thickness / width of a bottle's body, or of the +x fifth
  double end_ratio = 0;  // the wider end's width / the other's
  int prongs = 0;        // the most separate prongs at an end
  std::string reason;    // why not, when not plausible
};
CategoryFit category_fit(const geometry::Mesh& canonical, const Category& category);
// Throws InputError naming `where`, "shape", the reason and the features unless plausible.
void require_category_fit(const geometry::Mesh& canonical, const Category& category,
                          const std::string& where);

// Loads, scales, aligns and centres `file`. Throws InputError naming the file (see load_mesh)
// or, when the longest extent falls outside [min/2, 2*max] of the category's length range,
// naming --scale; or, unless `force`, when category_fit finds it implausible (naming the
// category, the reason and the features). `flip` turns the result end for end (the user's
// answer to a frame the rules got wrong: a bottle widest at its cap).
Imported import_mesh(const std::filesystem::path& file, const Category& category,
                     const geometry::MeshLoadOptions& options, bool force = false,
                     bool flip = false);

}  // namespace tograsp::objects
