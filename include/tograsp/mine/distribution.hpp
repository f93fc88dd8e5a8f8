#pragma once
// Pictures of mined grasps on a mesh, like the middle row of the paper's Fig. 1: the contact
// points g.p of every grasp mined for a (category, task), in the canonical object frame, drawn
// as a density on the mesh retrieved most often for that pair.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tograsp/dataset/mined.hpp"
#include "tograsp/geometry/mesh.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::mine {

using MinedByPair =
    std::map<std::pair<std::string, std::string>, std::vector<const dataset::MinedRecord*>>;

// Per-vertex sum of Gaussians (sigma metres) centred on `points`, scaled so the largest is 1
// (all 0 without points).
std::vector<double> contact_density(const geometry::Mesh& mesh,
                                    const std::vector<Eigen::Vector3d>& points, double sigma);

// For each pair with mined grasps: <dir>/<category>_<task>
// .png (two opposite views) and .ply (vertex colours), and <dir>/overview.png. Returns the PNG
// of each pair, relative to dir's parent. Throws InputError when a mesh is not in `library`.
std::map<std::pair<std::string, std::string>, std::string> write_distributions(
    const std::filesystem::path& dir, const MinedByPair& mined,
    const std::filesystem::path& library, const objects::CategoryRegistry& categories);

}  // namespace tograsp::mine
