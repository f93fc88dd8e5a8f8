#pragma once
// Colour maps for per-face values and the two-view picture of a mesh coloured by them (mined
// contact densities, TOG-T and TOG-S per face, the robot's value panels).
#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::render {

// Light grey (0) through yellow to red (1); RGB in [0, 1].
Eigen::Vector3f heat_colour(double t);
// Green at 0.5 and above (suitable, valid), light grey below; RGB in [0, 1].
Eigen::Vector3f suitable_colour(double t);

// Two opposite views of `mesh` (objects::sheet_view of the category and its back), faces
// coloured by colour(values[f]), with `title` on top: 512 x 256 BGR.
cv::Mat face_value_picture(const geometry::Mesh& mesh, const std::vector<float>& values,
                           const std::function<Eigen::Vector3f(double)>& colour,
                           const std::string& category, const std::string& title);

}  // namespace tograsp::render
