#pragma once
// Contact sheets: a grid of small orthographic pictures of meshes, flat-shaded with a z-buffer,
// faces coloured by part (grey when unlabelled): enough to check shapes and labels by eye, not
// a renderer.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/voxel.hpp"

namespace tograsp::objects {

struct SheetItem {
  const geometry::Mesh* mesh;
  std::string category;  // picks the viewing direction that shows the category's shape best
  std::string caption;
};

// Draws item i into `tile` (BGR, tile x tile pixels), e.g. with the ray caster.
using TileDrawer = std::function<void(std::size_t item, cv::Mat& tile)>;

// Writes a PNG (atomically) with `columns` tiles of `tile` pixels per row, captions and a legend
// of the part colours; tiles are rasterised here unless `draw` is given. Throws InputError if
// there is nothing to draw.
void write_contact_sheet(const std::vector<SheetItem>& items, const std::filesystem::path& png,
                         int columns = 8, int tile = 180, const TileDrawer& draw = {});

// The view that shows a category best (rows: image right, image up, towards the viewer) and
// the colour of part index `part` (RGB in [0, 1]; grey for -1) used by the sheets.
Eigen::Matrix3d sheet_view(const std::string& category);
// sheet_part_colour of each of the mesh's parts (one grey entry for an unlabelled mesh), as
// the renderer's Appearance wants them.
std::vector<Eigen::Vector3f> sheet_part_colours(const geometry::Mesh& mesh);

// The exposed faces of the occupied voxels as a mesh (for drawing grids with the same sheet).
geometry::Mesh voxel_surface_mesh(const geometry::VoxelGrid& grid);

}  // namespace tograsp::objects
