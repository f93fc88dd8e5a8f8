#pragma once
// A mesh library on disk:
//   <lib>/<category>/<id>/mesh.ply      the mesh in the canonical frame, metres
//                         parts.json    {"names": [...], "face_parts": [...]} (empty if unlabelled)
//                         voxels.binvox solid occupancy, 50^3, fitted as geometry::fit_frame
//                         meta.json     id, category, split, source, parameters, sizes
//   <lib>/settings/, <lib>/grasps/, <lib>/stability/   outputs of later stages (never categories)
// Each object directory is written atomically, so a listed object is always complete.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/objects/category.hpp"

namespace tograsp::objects {

inline constexpr int kLibraryFormat = 1;
inline constexpr int kVoxelResolution = 50;

struct LibraryObject {
  std::string id, category, split;
  geometry::Mesh mesh;
  nlohmann::json meta;  // everything in meta.json
};

struct ObjectEntry {
  std::string id, category, split;
  std::filesystem::path dir;
};

// Instance-level split of the index-th object of a category: every 10 objects hold one test
// (index % 10 == 1) and one validation (index % 10 == 2) object, so that even small sets
// have novel meshes in test.
std::string split_for_index(int index);

class Library {
 public:
  // Opens an existing library. Throws InputError if `dir` is missing, not a directory, or
  // holds an object directory without a readable meta.json.
  static Library open(const std::filesystem::path& dir);
  // Opens `dir`, creating it if needed.
  static Library create(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  // Entries sorted by category, then id; empty filters match everything.
  std::vector<ObjectEntry> entries(const std::string& category = "",
                                   const std::string& split = "") const;
  bool contains(const std::string& category, const std::string& id) const;
  // The object `id` (of any category); throws InputError naming the library and the id.
  const ObjectEntry& entry(const std::string& id) const;

  // Validates the mesh, computes its voxels and writes the object atomically, replacing an
  // object with the same id; `meta` gets id, category, split, format and sizes added. Safe to
  // call from several threads for different ids. entries() stays the snapshot taken at open.
  ObjectEntry add(const Category& category, const std::string& id, const std::string& split,
                  const geometry::Mesh& mesh, nlohmann::json meta) const;
  // Reads the mesh with its part labels; throws InputError naming the bad file.
  LibraryObject load(const ObjectEntry& entry) const;
  geometry::VoxelGrid load_voxels(const ObjectEntry& entry) const;

 private:
  explicit Library(std::filesystem::path dir);
  std::filesystem::path dir_;
  std::vector<ObjectEntry> entries_;
};

}  // namespace tograsp::objects
