#pragma once
// Mesh files through Assimp. Import: OBJ, OFF, PLY, STL, glTF/GLB (and whatever else Assimp
// reads). Export: .obj, .ply (binary), .stl (binary), .gltf, .glb. Assimp has no OFF writer.
#include <filesystem>
#include <string>

#include "tograsp/geometry/mesh.hpp"

namespace tograsp::geometry {

struct MeshLoadOptions {
  double scale = 1.0;   // multiplies every coordinate (file units -> metres)
  bool repair = false;  // drop zero-area faces instead of refusing the mesh
};

// The largest side of a mesh's bounding box load_mesh accepts (metres, after the scale). Far
// beyond any object or scene, but a mesh in millimetres without --scale still passes, to reach
// the importer's category-size check, which names the scale it needs.
inline constexpr double kMaxMeshExtent = 10'000;

// All triangles of the file's meshes, node transforms applied, vertices welded by position.
// No part labels. Throws InputError naming the file: missing, unreadable, no triangles,
// non-finite coordinates, wider than kMaxMeshExtent, bad scale, degenerate faces (unless
// repair), a PLY or STL header declaring more than the file holds or than core/declared.hpp's
// caps.
Mesh load_mesh(const std::filesystem::path& file, const MeshLoadOptions& options = {});

// Writes atomically; the format follows the extension (PLY as ASCII, STL as binary), with
// `vertex_colours` (RGB in [0, 1], one per vertex) when given and the format has them. Throws
// InputError for an unsupported extension or a colour count, IoError when writing fails.
void save_mesh(const Mesh& mesh, const std::filesystem::path& file,
               const std::vector<Eigen::Vector3f>& vertex_colours = {});

// The bytes of the file save_mesh would write for `extension` (".stl", ".obj", ...), in memory
// (e.g. for MuJoCo's virtual file system). Throws like save_mesh.
std::string mesh_file_bytes(const Mesh& mesh, const std::string& extension);

}  // namespace tograsp::geometry
