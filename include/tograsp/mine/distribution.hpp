#pragma once
// Pictures of mined grasps on a mesh, like the middle row of the paper's Fig. 1: the contact
// points g.p of every grasp mined for a (category, task), in the canonical object frame, drawn
// as a density on the mesh retrieved most often for that pair.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::mine {

using MinedByPair =
    std::map<std::pair<std::string, std::string>, std::vector<const nlohmann::json*>>;

// Per-vertex sum of Gaussians (sigma metres) centred on `points`, scaled so the largest is 1
// (all 0 without points).
std::vector<double> contact_density(const geometry::Mesh& mesh,
                                    const std::vector<Eigen::Vector3d>& points, double sigma);

// Light grey (0) through yellow to red (1); RGB in [0, 1].
Eigen::Vector3f heat_colour(double t);
// Green at 0.5 and above (suitable, valid), light grey below; RGB in [0, 1].
Eigen::Vector3f suitable_colour(double t);

// Two opposite views of `mesh` (objects::sheet_view of the category and its back), faces
// coloured by colour(values[f]), with `title` on top: 512 x 256 BGR.
cv::Mat face_value_picture(const geometry::Mesh& mesh, const std::vector<float>& values,
                           const std::function<Eigen::Vector3f(double)>& colour,
                           const std::string& category, const std::string& title);

// For each pair with mined grasps (records with "mesh_id" and "grasp"): <dir>/<category>_<task>
// .png (two opposite views) and .ply (vertex colours), and <dir>/overview.png. Returns the PNG
// of each pair, relative to dir's parent. Throws InputError when a mesh is not in `library`.
std::map<std::pair<std::string, std::string>, std::string> write_distributions(
    const std::filesystem::path& dir, const MinedByPair& mined,
    const std::filesystem::path& library, const objects::CategoryRegistry& categories);

}  // namespace tograsp::mine
