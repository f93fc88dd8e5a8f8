#include "tograsp/objects/library.hpp"

#include <algorithm>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/geometry/mesh_io.hpp"

namespace tograsp::objects {

namespace fs = std::filesystem;
using core::InputError;

namespace {

// Top-level folders of a library that hold stage outputs, not categories: settings, grasps,
// stability.
bool is_reserved_folder(const std::string& name) {
  return name == "settings" || name == "grasps" || name == "stability" ||
         name.rfind("stability-", 0) == 0;  // another gripper's labels, view labels
}

}  // namespace

std::string split_for_index(int index) {
  const int r = index % 10;
  return r == 1 ? "test" : r == 2 ? "val" : "train";
}

namespace {
nlohmann::json read_json(const fs::path& file) {
  try {
    return nlohmann::json::parse(core::read_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), "", std::string("valid JSON (") + e.what() + ")");
  }
}

std::string dump(const nlohmann::json& j) {
  return j.dump(1) + "\n";
}
}  // namespace

Library::Library(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  for (const auto& cat : fs::directory_iterator(dir_, ec)) {
    if (!cat.is_directory() || core::is_temporary_name(cat.path())) continue;
    const std::string cname = cat.path().filename().string();
    if (cname.empty() || cname[0] == '.' || is_reserved_folder(cname)) continue;
    for (const auto& obj : fs::directory_iterator(cat.path())) {
      if (!obj.is_directory() || core::is_temporary_name(obj.path())) continue;
      const nlohmann::json meta = read_json(obj.path() / "meta.json");
      if (!meta.contains("split") || !meta["split"].is_string()) {
        throw InputError((obj.path() / "meta.json").string(), "split", "a string");
      }
      entries_.push_back(
          {obj.path().filename().string(), cname, meta["split"].get<std::string>(), obj.path()});
    }
  }
  if (ec) throw InputError(dir_.string(), "", "a readable library directory");
  std::sort(entries_.begin(), entries_.end(), [](const ObjectEntry& a, const ObjectEntry& b) {
    return std::tie(a.category, a.id) < std::tie(b.category, b.id);
  });
}

Library Library::open(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir.string(), "", "an existing library directory");
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "a library directory");
  return Library(dir);
}

Library Library::create(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw core::IoError(dir.string() + ": cannot create library directory: " + ec.message());
  return open(dir);
}

std::vector<ObjectEntry> Library::entries(const std::string& category,
                                          const std::string& split) const {
  std::vector<ObjectEntry> out;
  for (const auto& e : entries_) {
    if ((category.empty() || e.category == category) && (split.empty() || e.split == split)) {
      out.push_back(e);
    }
  }
  return out;
}

bool Library::contains(const std::string& category, const std::string& id) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const ObjectEntry& e) { return e.category == category && e.id == id; });
}

const ObjectEntry& Library::entry(const std::string& id) const {
  const auto it = std::find_if(entries_.begin(), entries_.end(),
                               [&](const ObjectEntry& e) { return e.id == id; });
  if (it == entries_.end())
    throw InputError(dir_.string(), "--id " + id, "an object of the library");
  return *it;
}

ObjectEntry Library::add(const Category& category, const std::string& id, const std::string& split,
                         const geometry::Mesh& mesh, nlohmann::json meta) const {
  if (id.empty() || id.find('/') != std::string::npos || id[0] == '.') {
    throw InputError("--id", "'" + id + "'", "a non-empty name without '/' or a leading '.'");
  }
  geometry::validate(mesh, id);
  const Eigen::AlignedBox3d box = geometry::bounds(mesh);
  const geometry::VoxelGrid grid =
      geometry::voxelize_solid(mesh, geometry::fit_frame(box, kVoxelResolution, 1));
  meta["format"] = kLibraryFormat;
  meta["id"] = id;
  meta["category"] = category.name;
  meta["split"] = split;
  meta["faces"] = mesh.faces.size();
  meta["vertices"] = mesh.vertices.size();
  meta["extent_m"] = {box.sizes().x(), box.sizes().y(), box.sizes().z()};
  meta["watertight"] = geometry::is_watertight(mesh);
  meta["voxels"] = {{"resolution", kVoxelResolution}, {"pad", 1}, {"occupied", grid.count()}};
  const nlohmann::json parts = {
      {"names", mesh.has_parts() ? mesh.part_names : std::vector<std::string>{}},
      {"face_parts", mesh.face_parts}};
  const fs::path dir = dir_ / category.name / id;
  core::write_dir_atomic(dir, [&](const fs::path& tmp) {
    geometry::save_mesh(mesh, tmp / "mesh.ply");
    core::write_file_atomic(tmp / "parts.json", dump(parts));
    geometry::save_binvox(grid, tmp / "voxels.binvox");
    core::write_file_atomic(tmp / "meta.json", dump(meta));
  });
  return {id, category.name, split, dir};
}

LibraryObject Library::load(const ObjectEntry& entry) const {
  LibraryObject obj;
  obj.id = entry.id;
  obj.category = entry.category;
  obj.split = entry.split;
  obj.meta = read_json(entry.dir / "meta.json");
  obj.mesh = geometry::load_mesh(entry.dir / "mesh.ply");
  const fs::path parts_file = entry.dir / "parts.json";
  const nlohmann::json parts = read_json(parts_file);
  try {
    obj.mesh.part_names = parts.at("names").get<std::vector<std::string>>();
    obj.mesh.face_parts = parts.at("face_parts").get<std::vector<int>>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(parts_file.string(), "names, face_parts", "a list of strings and of integers");
  }
  geometry::validate(obj.mesh, parts_file.string());
  return obj;
}

geometry::VoxelGrid Library::load_voxels(const ObjectEntry& entry) const {
  return geometry::load_binvox(entry.dir / "voxels.binvox");
}

}  // namespace tograsp::objects
