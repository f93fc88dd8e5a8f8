#pragma once
// Contact sheets: a grid of small orthographic pictures of meshes, flat-shaded with a z-buffer,
// faces coloured by part (grey when unlabelled): enough to check shapes and labels by eye, not
// a renderer.
#include <filesystem>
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

// Writes a PNG (atomically) with `columns` tiles of `tile` pixels per row and a legend of the
// part colours. Throws InputError if there is nothing to draw.
void write_contact_sheet(const std::vector<SheetItem>& items, const std::filesystem::path& png,
                         int columns = 8, int tile = 180);

// The exposed faces of the occupied voxels as a mesh (for drawing grids with the same sheet).
geometry::Mesh voxel_surface_mesh(const geometry::VoxelGrid& grid);

}  // namespace tograsp::objects
