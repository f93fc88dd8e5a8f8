#include "tograsp/geometry/mesh_io.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cmath>
#include <map>
#include <memory>

#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::geometry {

using core::InputError;

Mesh load_mesh(const std::filesystem::path& file, const MeshLoadOptions& options) {
  const std::string where = file.string();
  if (!(options.scale > 0) || !std::isfinite(options.scale)) {
    throw InputError(where, "--scale", "a positive finite factor");
  }
  if (core::read_head(file, 1).empty()) throw InputError(where, "", "a non-empty mesh file");
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  // Assimp 5.2's PLY reader loops forever on a header that never ends, and its readers
  // allocate whatever a header declares.
  if (ext == ".ply") core::check_ply_header(file, core::kMaxMeshElements);
  if (ext == ".stl") core::check_stl_size(file);
  Assimp::Importer importer;
  // Drop everything but positions so that JoinIdenticalVertices welds UV and normal seams.
  importer.SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(file.string(), 0);
  if (!scene || !scene->mRootNode) {
    throw InputError(
        where, "", std::string("a mesh file Assimp can read (") + importer.GetErrorString() + ")");
  }
  // Assimp 5.2 misreads some binary PLY files (empty faces, indices past the vertices), and its
  // triangulation then aborts the process; check the faces before any post-processing.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      const bool bad_index = std::any_of(face.mIndices, face.mIndices + face.mNumIndices,
                                         [&](unsigned i) { return i >= am->mNumVertices; });
      if (face.mNumIndices == 0 || bad_index) {
        throw InputError(where, "face " + std::to_string(f),
                         "vertex indices within the vertex list (Assimp 5.2 misreads some binary "
                         "PLY files: save it as ASCII PLY or OBJ)");
      }
    }
  }
  scene = importer.ApplyPostProcessing(aiProcess_RemoveComponent | aiProcess_Triangulate |
                                       aiProcess_PreTransformVertices | aiProcess_SortByPType |
                                       aiProcess_JoinIdenticalVertices);
  if (!scene) {
    throw InputError(
        where, "", std::string("a mesh file Assimp can read (") + importer.GetErrorString() + ")");
  }
  Mesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int offset = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.emplace_back(Eigen::Vector3d(p.x, p.y, p.z) * options.scale);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.faces.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                              offset + static_cast<int>(face.mIndices[1]),
                              offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh.faces.empty()) throw InputError(where, "faces", "at least one triangle");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      throw InputError(where, "vertex " + std::to_string(i), "finite coordinates");
    }
  }
  const Eigen::Vector3d extent = bounds(mesh).sizes();
  if (!(extent.maxCoeff() <= kMaxMeshExtent))
    throw InputError(
        where, "vertices",
        fmt::format("an object at most {} m across after --scale (this one is {:.3g} m)",
                    kMaxMeshExtent, extent.maxCoeff()));
  if (options.repair) {
    const std::size_t removed = remove_degenerate_faces(mesh);
    if (removed) spdlog::info("{}: dropped {} zero-area faces", where, removed);
  }
  validate(mesh, where);
  return mesh;
}

namespace {
const char* export_format(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  static const std::map<std::string, const char*> kFormats = {
      {".obj", "objnomtl"},
      {".ply", "ply"},  // ASCII: Assimp 5.2 misreads some binary PLY,
      {".stl", "stlb"},
      {".gltf", "gltf2"},
      {".glb", "glb2"}};
  const auto it = kFormats.find(ext);
  if (it == kFormats.end()) {
    throw InputError(file.string(), "extension", ".obj, .ply, .stl, .gltf or .glb");
  }
  return it->second;
}
}  // namespace

namespace {

// An Assimp scene holding one mesh (and its vertex colours, if any).
std::unique_ptr<aiScene> make_scene(const Mesh& mesh, const std::vector<Eigen::Vector3f>& colours) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMaterials = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh() };
  scene->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mRootNode->mNumMeshes = 1;
  aiMesh* am = scene->mMeshes[0];
  am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  am->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  am->mVertices = new aiVector3D[am->mNumVertices];
  for (unsigned v = 0; v < am->mNumVertices; ++v) {
    const auto& p = mesh.vertices[v];
    am->mVertices[v] =
        aiVector3D(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  if (!colours.empty()) {
    am->mColors[0] = new aiColor4D[am->mNumVertices];
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const auto& c = colours[v];
      am->mColors[0][v] = aiColor4D(c.x(), c.y(), c.z(), 1.f);
    }
  }
  am->mNumFaces = static_cast<unsigned>(mesh.faces.size());
  am->mFaces = new aiFace[am->mNumFaces];
  for (unsigned f = 0; f < am->mNumFaces; ++f) {
    am->mFaces[f].mNumIndices = 3;
    am->mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) am->mFaces[f].mIndices[k] = static_cast<unsigned>(mesh.faces[f][k]);
  }
  return scene;
}

}  // namespace

namespace {
// Assimp's export of `mesh` into memory (`name` for messages). A format that writes one file
// then fails on a full disk in core::write_file_atomic with one message, not inside Assimp's
// writer; formats of several files (OBJ with its .mtl, glTF with its .bin) come as blobs whose
// cross references are placeholders, so save_mesh lets Assimp write those itself.
struct Encoded {
  std::unique_ptr<Assimp::Exporter> exporter = std::make_unique<Assimp::Exporter>();
  std::unique_ptr<aiScene> scene;
  const aiExportDataBlob* blob = nullptr;
};
Encoded encode_mesh(const Mesh& mesh, const std::string& name, const char* format,
                    const std::vector<Eigen::Vector3f>& vertex_colours) {
  validate(mesh, name);
  if (!vertex_colours.empty() && vertex_colours.size() != mesh.vertices.size())
    throw InputError(name, "vertex colours", "one per vertex");
  Encoded e;
  e.scene = make_scene(mesh, vertex_colours);
  e.blob = e.exporter->ExportToBlob(e.scene.get(), format);
  if (!e.blob)
    throw core::IoError(name + ": cannot encode mesh (" + e.exporter->GetErrorString() + ")");
  return e;
}
std::string_view bytes(const aiExportDataBlob& blob) {
  return {static_cast<const char*>(blob.data), blob.size};
}
}  // namespace

void save_mesh(const Mesh& mesh, const std::filesystem::path& file,
               const std::vector<Eigen::Vector3f>& vertex_colours) {
  const char* format = export_format(file);
  const Encoded e = encode_mesh(mesh, file.string(), format, vertex_colours);
  if (!e.blob->next) return core::write_file_atomic(file, bytes(*e.blob));
  core::write_atomic_with(file, [&](const std::filesystem::path& tmp) {
    if (e.exporter->Export(e.scene.get(), format, tmp.string()) != AI_SUCCESS)
      throw core::IoError(file.string() + ": cannot write mesh (" + e.exporter->GetErrorString() +
                          ")");
  });
}

std::string mesh_file_bytes(const Mesh& mesh, const std::string& extension) {
  return std::string(
      bytes(*encode_mesh(mesh, "mesh" + extension, export_format("mesh" + extension), {}).blob));
}

}  // namespace tograsp::geometry
