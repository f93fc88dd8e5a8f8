#include "tograsp/mine/distribution.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/render/colour_map.hpp"

namespace tograsp::mine {

namespace fs = std::filesystem;

std::vector<double> contact_density(const geometry::Mesh& mesh,
                                    const std::vector<Eigen::Vector3d>& points, double sigma) {
  std::vector<double> d(mesh.vertices.size(), 0.0);
  const double k = -0.5 / (sigma * sigma);
  for (std::size_t v = 0; v < d.size(); ++v)
    for (const auto& p : points) d[v] += std::exp(k * (mesh.vertices[v] - p).squaredNorm());
  const double top = d.empty() ? 0 : *std::max_element(d.begin(), d.end());
  if (top > 0)
    for (auto& x : d) x /= top;
  return d;
}

std::map<std::pair<std::string, std::string>, std::string> write_distributions(
    const fs::path& dir, const MinedByPair& mined, const fs::path& library,
    const objects::CategoryRegistry& reg) {
  std::map<std::pair<std::string, std::string>, std::string> out;
  std::vector<cv::Mat> tiles;
  const auto lib = objects::Library::open(library);
  for (const auto& [pair, records] : mined) {
    if (records.empty()) continue;
    const auto& [category, task] = pair;
    reg.get(category, "mined category");
    // The mesh retrieved most often (ties: the first id) carries every contact of the pair:
    // all are in the category's canonical frame.
    std::map<std::string, int> votes;
    for (const auto* r : records) ++votes[r->mesh_id];
    const std::string id =
        std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
          return a.second < b.second;
        })->first;
    if (!lib.contains(category, id))
      throw core::InputError(library.string(), category + "/" + id, "a mesh of the library");
    geometry::Mesh mesh;
    for (const auto& e : lib.entries(category))
      if (e.id == id) mesh = lib.load(e).mesh;
    std::vector<Eigen::Vector3d> points;
    for (const auto* r : records) points.push_back(r->grasp->point);
    const auto density = contact_density(mesh, points, 0.01);
    std::vector<Eigen::Vector3f> vertex_colours;
    for (const double x : density) vertex_colours.push_back(render::heat_colour(x));
    std::vector<float> face_density(mesh.faces.size());
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const auto& t = mesh.faces[f];
      face_density[f] = static_cast<float>((density[t[0]] + density[t[1]] + density[t[2]]) / 3);
    }
    const cv::Mat pic = render::face_value_picture(
        mesh, face_density, render::heat_colour, category,
        fmt::format("{} / {}: {} grasps on {}", category, task, records.size(), id));
    const std::string stem = category + "_" + task;
    core::make_directories(dir);
    core::write_png(dir / (stem + ".png"), pic);
    geometry::save_mesh(mesh, dir / (stem + ".ply"), vertex_colours);
    out[pair] = (dir.filename() / (stem + ".png")).generic_string();
    tiles.push_back(pic);
  }
  if (!tiles.empty()) core::write_png(dir / "overview.png", core::tile_grid(tiles, 2));
  return out;
}

}  // namespace tograsp::mine
