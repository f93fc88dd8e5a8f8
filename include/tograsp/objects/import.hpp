#pragma once
// Outside meshes (ShapeNet OBJ, ModelNet OFF, YCB OBJ, ...) brought into a category's
// canonical frame. Alignment (docs/objects.md): principal axes of area-weighted surface
// samples, then per-category rules — bottle: longest axis = z, cap up; knife: longest = x
// towards the blade, thinnest = z, +y towards the thicker blade side (the spine); spoon:
// longest = x towards the bowl, thinnest = z towards the side the bowl opens to. Other
// categories: principal axes only.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

// How the ends of the main axis were told apart (docs/objects.md, "Which end is the tip").
// Each category's cues vote for the tip (a bottle's cap, a knife's blade, a spoon's bowl):
// bottle: the narrower end; knife: the thinner end; spoon: the wider and more concave end.
struct Ends {
  double contrast = 0;  // exp |sum of the cues' log ratios|: 1 when the ends look alike; 0: no rule
  bool sure = true;     // contrast >= sure_ends(category)
  std::string cues;     // each cue's ratio, for messages
  Eigen::Vector3d tip_direction = Eigen::Vector3d::Zero();  // file frame, unit; zero: no rule
};

// A file direction as --up takes it: "+z" within 20 deg of an axis, else "0.61,0.79,-0.08".
std::string axis_text(const Eigen::Vector3d& direction);
// The unit file direction `text` names: a signed axis ("+x", "-z") or three numbers
// ("0.6,0.8,0"). Throws InputError naming `where` and the text otherwise.
Eigen::Vector3d parse_up_direction(const std::string& text, const std::string& where);

struct Imported {
  geometry::Mesh mesh;               // canonical frame, bounding-box centre at the origin
  Eigen::Affine3d T_canonical_file;  // maps file coordinates (before scale) to canonical
  Ends ends;
};

// The contrast below which a category's ends are not told apart with confidence, measured on
// procedural objects, the YCB scans and shapes built to break the rules (docs/objects.md).
double sure_ends(const Category& category);

// The rotation R_canonical_file for a mesh in metres; throws InputError if it has no area.
// `ends` receives how the ends were decided. `up` (file frame), when given, decides instead:
// the tip goes to the end it points to; InputError naming --up if it is over 45 deg from the
// long axis.
Eigen::Matrix3d canonical_rotation(const geometry::Mesh& mesh, const Category& category,
                                   Ends* ends = nullptr, const Eigen::Vector3d* up = nullptr);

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

// What the user says about a mesh's frame and shape (objects import's flags).
struct ImportChoices {
  bool force = false;                 // take a shape category_fit finds implausible
  bool flip = false;                  // turn the result end for end (the rules got the ends wrong)
  std::optional<Eigen::Vector3d> up;  // file axis towards the tip: decides the ends
};

// Loads, scales, aligns and centres `file`. Throws InputError naming the file (see load_mesh);
// or naming --scale when the longest extent falls outside [min/2, 2*max] of the category's
// length range; or naming --up when both `up` and `flip` are given, or "frame" when the ends
// are not sure and neither was (the message says which file axis the rule took for the tip);
// or, unless `force`,
// when category_fit finds the shape implausible (naming the category, reason and features).
Imported import_mesh(const std::filesystem::path& file, const Category& category,
                     const geometry::MeshLoadOptions& options, const ImportChoices& choices = {});

}  // namespace tograsp::objects
