#include "tograsp/objects/sheet.hpp"

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"

namespace tograsp::objects {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

// Rows: image right, image up, towards the viewer.
}  // namespace

Matrix3d sheet_view(const std::string& category) {
  auto make = [](const Vector3d& right, const Vector3d& up, double elevation_deg) {
    const double e = elevation_deg * M_PI / 180;
    const Vector3d w = right.cross(up);
    Matrix3d v;
    v.row(0) = right;
    v.row(1) = std::cos(e) * up - std::sin(e) * w;
    v.row(2) = std::cos(e) * w + std::sin(e) * up;
    return v;
  };
  const Vector3d x = Vector3d::UnitX(), y = Vector3d::UnitY(), z = Vector3d::UnitZ();
  if (category == "bottle") return make((x + 0.3 * y).normalized(), z, 20);
  if (category == "knife") return make(x, y, 15);
  if (category == "spoon") return make(x, z, 40);
  if (category == "hand") return make(x, y, 35);  // from the palm side
  return make(x, z, 25);
}

namespace {

cv::Scalar part_colour(int part) {
  static const cv::Scalar kColours[] = {{180, 119, 31},  {14, 127, 255},  {44, 160, 44},
                                        {40, 39, 214},   {189, 103, 148}, {75, 86, 140},
                                        {194, 119, 227}, {34, 189, 188}};
  if (part < 0) return {170, 170, 170};
  return kColours[part % 8];
}

// Flat-shaded triangles with a z-buffer, fitted into `box`.
void draw_mesh(cv::Mat& img, const cv::Rect& box, const geometry::Mesh& mesh,
               const Matrix3d& view) {
  std::vector<Vector3d> v;
  for (const auto& p : mesh.vertices) v.push_back(view * p);
  Eigen::AlignedBox3d b;
  for (const auto& p : v) b.extend(p);
  const double span = std::max(b.sizes().x(), b.sizes().y());
  const double s = 0.86 * std::min(box.width, box.height) / std::max(span, 1e-9);
  const Vector3d c = b.center();
  for (auto& p : v) {
    p = Vector3d(box.width / 2.0 + s * (p.x() - c.x()), box.height / 2.0 - s * (p.y() - c.y()),
                 p.z());
  }
  cv::Mat depth(box.height, box.width, CV_64F, cv::Scalar(-1e30));
  const Vector3d light = Vector3d(0.3, 0.5, 1.0).normalized();
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Vector3d &p0 = v[t[0]], &p1 = v[t[1]], &p2 = v[t[2]];
    const double area =
        (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
    if (std::abs(area) < 1e-12) continue;
    const Vector3d n = (view * (mesh.vertices[t[1]] - mesh.vertices[t[0]]))
                           .cross(view * (mesh.vertices[t[2]] - mesh.vertices[t[0]]))
                           .normalized();
    const double shade = 0.35 + 0.65 * std::abs(n.dot(light));
    const cv::Scalar colour = part_colour(mesh.has_parts() ? mesh.face_parts[f] : -1) * shade;
    const cv::Vec3b bgr(static_cast<uchar>(colour[0]), static_cast<uchar>(colour[1]),
                        static_cast<uchar>(colour[2]));
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p0.x(), p1.x(), p2.x()}))));
    const int x1 =
        std::min(box.width - 1, static_cast<int>(std::ceil(std::max({p0.x(), p1.x(), p2.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p0.y(), p1.y(), p2.y()}))));
    const int y1 =
        std::min(box.height - 1, static_cast<int>(std::ceil(std::max({p0.y(), p1.y(), p2.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((p1.x() - px) * (p2.y() - py) - (p2.x() - px) * (p1.y() - py)) / area;
        const double w1 = ((p2.x() - px) * (p0.y() - py) - (p0.x() - px) * (p2.y() - py)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * p0.z() + w1 * p1.z() + w2 * p2.z();
        double& d = depth.at<double>(y, x);
        if (z <= d) continue;
        d = z;
        img.at<cv::Vec3b>(box.y + y, box.x + x) = bgr;
      }
    }
  }
}

Eigen::Vector3f sheet_part_colour(int part) {
  const cv::Scalar c = part_colour(part);
  return Eigen::Vector3f(static_cast<float>(c[2] / 255), static_cast<float>(c[1] / 255),
                         static_cast<float>(c[0] / 255));
}

}  // namespace

std::vector<Eigen::Vector3f> sheet_part_colours(const geometry::Mesh& mesh) {
  std::vector<Eigen::Vector3f> colours;
  for (std::size_t p = 0; p < std::max<std::size_t>(1, mesh.part_names.size()); ++p)
    colours.push_back(sheet_part_colour(mesh.has_parts() ? static_cast<int>(p) : -1));
  return colours;
}

void write_contact_sheet(const std::vector<SheetItem>& items, const std::filesystem::path& png,
                         int columns, int tile, const TileDrawer& draw) {
  if (items.empty()) throw core::InputError(png.string(), "objects", "at least one to draw");
  // One legend line per category: its parts and their colours.
  std::map<std::string, std::vector<std::string>> legend;
  for (const auto& item : items) {
    if (item.mesh->has_parts()) legend.emplace(item.category, item.mesh->part_names);
  }
  const int caption_h = 18, line_h = 18, legend_h = 6 + line_h * static_cast<int>(legend.size());
  const int cols = std::min<int>(columns, static_cast<int>(items.size()));
  const int rows = (static_cast<int>(items.size()) + cols - 1) / cols;
  cv::Mat img(legend_h + rows * (tile + caption_h), std::max(cols * tile, 480), CV_8UC3,
              cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < items.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    const cv::Rect box(c * tile, legend_h + r * (tile + caption_h), tile, tile);
    cv::rectangle(img, box, cv::Scalar(225, 225, 225));
    if (draw) {
      cv::Mat view = img(box);
      draw(i, view);
    } else {
      draw_mesh(img, box, *items[i].mesh, sheet_view(items[i].category));
    }
    cv::putText(img, items[i].caption, {box.x + 4, box.y + tile + 13}, cv::FONT_HERSHEY_SIMPLEX,
                0.38, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  int y = 4;
  for (const auto& [category, names] : legend) {
    const auto text = [&](const std::string& t, int x) {
      cv::putText(img, t, {x, y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(30, 30, 30), 1,
                  cv::LINE_AA);
      return x + 8 * static_cast<int>(t.size());
    };
    int x = text((category.empty() ? "parts" : category) + ":", 6) + 6;
    for (std::size_t p = 0; p < names.size(); ++p) {
      cv::rectangle(img, cv::Rect(x, y + 2, 12, 12), part_colour(static_cast<int>(p)), cv::FILLED);
      x = text(names[p], x + 16) + 10;
    }
    y += line_h;
  }
  core::write_png(png, img);
}

geometry::Mesh voxel_surface_mesh(const geometry::VoxelGrid& grid) {
  geometry::Mesh m;
  const int n = grid.n();
  auto occupied = [&](int x, int y, int z) {
    return x >= 0 && y >= 0 && z >= 0 && x < n && y < n && z < n && grid.at(x, y, z);
  };
  const double s = grid.frame.voxel_size;
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        if (!grid.at(x, y, z)) continue;
        const Vector3d lo = grid.frame.origin + Vector3d(x, y, z) * s;
        for (int axis = 0; axis < 3; ++axis) {
          for (int dir = -1; dir <= 1; dir += 2) {
            Eigen::Vector3i nb(x, y, z);
            nb[axis] += dir;
            if (occupied(nb.x(), nb.y(), nb.z())) continue;
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            Vector3d corner = lo;
            if (dir > 0) corner[axis] += s;
            const int base = static_cast<int>(m.vertices.size());
            Vector3d du = Vector3d::Zero(), dw = Vector3d::Zero();
            du[u] = s, dw[w] = s;
            m.vertices.insert(m.vertices.end(),
                              {corner, corner + du, corner + du + dw, corner + dw});
            if (dir > 0) {
              m.faces.emplace_back(base, base + 1, base + 2),
                  m.faces.emplace_back(base, base + 2, base + 3);
            } else {
              m.faces.emplace_back(base, base + 2, base + 1),
                  m.faces.emplace_back(base, base + 3, base + 2);
            }
          }
        }
      }
  return m;
}

}  // namespace tograsp::objects
