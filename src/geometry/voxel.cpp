#include "tograsp/geometry/voxel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/parallel.hpp"

namespace tograsp::geometry {

using core::InputError;

GridFrame fit_frame(const Eigen::AlignedBox3d& box, int n, int pad) {
  if (n < 1) throw InputError("voxel grid", "resolution", "at least 1");
  if (pad < 0 || 2 * pad >= n) throw InputError("voxel grid", "padding", "in [0, n/2)");
  if (box.isEmpty()) throw InputError("voxel grid", "shape", "a non-empty bounding box");
  const double extent = box.sizes().maxCoeff();
  if (!(extent > 0) || !std::isfinite(extent)) {
    throw InputError("voxel grid", "shape", "a finite bounding box with non-zero size");
  }
  GridFrame f;
  f.n = n;
  // A hair larger than exact, so that the extreme faces fall strictly inside the first and
  // last layers after the padding instead of touching the padding itself.
  f.voxel_size = extent / (n - 2 * pad) * (1 + 1e-6);
  f.origin = box.center() - Eigen::Vector3d::Constant(0.5 * n * f.voxel_size);
  return f;
}

VoxelGrid::VoxelGrid(const GridFrame& f)
    : frame(f), occupancy(static_cast<std::size_t>(f.n) * f.n * f.n, 0) {}

Eigen::Vector3d VoxelGrid::center(int x, int y, int z) const {
  return frame.origin + (Eigen::Vector3d(x, y, z).array() + 0.5).matrix() * frame.voxel_size;
}

std::size_t VoxelGrid::count() const {
  return static_cast<std::size_t>(std::count(occupancy.begin(), occupancy.end(), 1));
}

namespace {

// Triangle / cube overlap by the separating-axis theorem (Akenine-Moeller 2001): the three box
// normals (implied by the voxel range), the triangle normal and the nine edge cross products.
struct TriangleSat {
  std::array<Eigen::Vector3d, 10> axes;        // 9 edge axes, then the face normal
  std::array<std::array<double, 3>, 10> proj;  // vertex projections on each axis
  std::array<double, 10> radius_factor;        // |ax| + |ay| + |az|

  TriangleSat(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d e[3] = {b - a, c - b, a - c};
    int k = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) axes[k++] = Eigen::Vector3d::Unit(i).cross(e[j]);
    }
    axes[9] = e[0].cross(e[1]);
    for (k = 0; k < 10; ++k) {
      proj[k] = {axes[k].dot(a), axes[k].dot(b), axes[k].dot(c)};
      radius_factor[k] = axes[k].cwiseAbs().sum();
    }
  }

  bool overlaps(const Eigen::Vector3d& center, double half) const {
    for (int k = 0; k < 10; ++k) {
      const double offset = axes[k].dot(center);
      const double lo = std::min({proj[k][0], proj[k][1], proj[k][2]}) - offset;
      const double hi = std::max({proj[k][0], proj[k][1], proj[k][2]}) - offset;
      const double r = half * radius_factor[k];
      if (lo > r || hi < -r) return false;
    }
    return true;
  }
};

int clamp_index(double v, int n) {
  return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1);
}

}  // namespace

VoxelGrid voxelize_surface(const Mesh& mesh, const GridFrame& frame) {
  VoxelGrid grid(frame);
  const int n = frame.n;
  const double s = frame.voxel_size;
  for (const auto& f : mesh.faces) {
    // In voxel units relative to the origin, so that voxel (x,y,z) has centre (x,y,z)+0.5.
    const Eigen::Vector3d a = (mesh.vertices[f[0]] - frame.origin) / s;
    const Eigen::Vector3d b = (mesh.vertices[f[1]] - frame.origin) / s;
    const Eigen::Vector3d c = (mesh.vertices[f[2]] - frame.origin) / s;
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    if ((hi.array() < 0).any() || (lo.array() >= n).any()) continue;
    const int x0 = clamp_index(lo.x(), n), x1 = clamp_index(hi.x(), n);
    const int y0 = clamp_index(lo.y(), n), y1 = clamp_index(hi.y(), n);
    const int z0 = clamp_index(lo.z(), n), z1 = clamp_index(hi.z(), n);
    if (x0 == x1 && y0 == y1 && z0 == z1) {
      grid.occupancy[grid.index(x0, y0, z0)] = 1;
      continue;
    }
    const TriangleSat sat(a, b, c);
    for (int x = x0; x <= x1; ++x) {
      for (int y = y0; y <= y1; ++y) {
        for (int z = z0; z <= z1; ++z) {
          auto& cell = grid.occupancy[grid.index(x, y, z)];
          if (!cell && sat.overlaps(Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5), 0.5)) cell = 1;
        }
      }
    }
  }
  return grid;
}

VoxelGrid voxelize_solid(const Mesh& mesh, const GridFrame& frame) {
  VoxelGrid grid = voxelize_surface(mesh, frame);
  const int n = frame.n;
  // 0 = unknown empty, 1 = surface, 2 = reached from outside.
  std::vector<std::uint8_t>& occ = grid.occupancy;
  std::vector<int> stack;
  auto push = [&](int x, int y, int z) {
    const std::size_t i = grid.index(x, y, z);
    if (occ[i] == 0) {
      occ[i] = 2;
      stack.push_back(static_cast<int>(i));
    }
  };
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      push(0, a, b), push(n - 1, a, b), push(a, 0, b), push(a, n - 1, b), push(a, b, 0),
          push(a, b, n - 1);
    }
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int z = i % n, y = (i / n) % n, x = i / (n * n);
    if (x > 0) push(x - 1, y, z);
    if (x < n - 1) push(x + 1, y, z);
    if (y > 0) push(x, y - 1, z);
    if (y < n - 1) push(x, y + 1, z);
    if (z > 0) push(x, y, z - 1);
    if (z < n - 1) push(x, y, z + 1);
  }
  for (auto& v : occ) v = v == 2 ? 0 : 1;
  return grid;
}

VoxelGrid voxelize_points(const std::vector<Eigen::Vector3d>& points, const GridFrame& frame) {
  VoxelGrid grid(frame);
  const int n = frame.n;
  for (const auto& p : points) {
    const Eigen::Vector3d q = (p - frame.origin) / frame.voxel_size;
    if (!q.allFinite() || (q.array() < 0).any() || (q.array() > n).any()) continue;
    grid.occupancy[grid.index(std::min(int(q.x()), n - 1), std::min(int(q.y()), n - 1),
                              std::min(int(q.z()), n - 1))] = 1;
  }
  return grid;
}

namespace {
void require_same_resolution(const VoxelGrid& a, const VoxelGrid& b) {
  if (a.n() != b.n()) {
    throw InputError("voxel F1", "resolution " + std::to_string(b.n()),
                     "the same resolution as the other grid (" + std::to_string(a.n()) + ")");
  }
}
}  // namespace

double f1_score(const VoxelGrid& a, const VoxelGrid& b) {
  require_same_resolution(a, b);
  std::size_t both = 0, na = 0, nb = 0;
  for (std::size_t i = 0; i < a.occupancy.size(); ++i) {
    na += a.occupancy[i];
    nb += b.occupancy[i];
    both += a.occupancy[i] & b.occupancy[i];
  }
  if (na + nb == 0) return 1.0;
  return 2.0 * static_cast<double>(both) / static_cast<double>(na + nb);
}

std::vector<double> pairwise_f1(const std::vector<VoxelGrid>& grids) {
  const std::size_t m = grids.size();
  std::vector<std::vector<std::uint64_t>> bits(m);  // occupancy packed 64 voxels a word
  std::vector<std::size_t> counts(m, 0);
  for (std::size_t k = 0; k < m; ++k) {
    require_same_resolution(grids[0], grids[k]);
    const auto& occ = grids[k].occupancy;
    bits[k].assign((occ.size() + 63) / 64, 0);
    for (std::size_t i = 0; i < occ.size(); ++i)
      if (occ[i]) bits[k][i / 64] |= std::uint64_t{1} << (i % 64), ++counts[k];
  }
  std::vector<double> f1(m * m, 1.0);
  // Row i writes the pairs (i, j > i) and their mirrors: no two rows touch one entry.
  core::parallel_for(m, [&](std::size_t i) {
    for (std::size_t j = i + 1; j < m; ++j) {
      std::size_t both = 0;
      for (std::size_t w = 0; w < bits[i].size(); ++w)
        both += static_cast<std::size_t>(__builtin_popcountll(bits[i][w] & bits[j][w]));
      const std::size_t total = counts[i] + counts[j];
      f1[i * m + j] = f1[j * m + i] =
          total ? 2.0 * static_cast<double>(both) / static_cast<double>(total) : 1.0;
    }
  });
  return f1;
}

namespace {
// binvox stores y fastest, then z, then x.
std::size_t binvox_index(int x, int y, int z, int n) {
  return (static_cast<std::size_t>(x) * n + z) * n + y;
}
}  // namespace

void save_binvox(const VoxelGrid& grid, const std::filesystem::path& file) {
  const int n = grid.n();
  std::vector<std::uint8_t> linear(grid.occupancy.size());
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) linear[binvox_index(x, y, z, n)] = grid.at(x, y, z);
  std::ostringstream out;
  out.precision(17);
  out << "#binvox 1\ndim " << n << ' ' << n << ' ' << n << "\ntranslate " << grid.frame.origin.x()
      << ' ' << grid.frame.origin.y() << ' ' << grid.frame.origin.z() << "\nscale "
      << grid.frame.voxel_size * n << "\ndata\n";
  for (std::size_t i = 0; i < linear.size();) {
    std::size_t run = 1;
    while (i + run < linear.size() && run < 255 && linear[i + run] == linear[i]) ++run;
    out.put(static_cast<char>(linear[i]));
    out.put(static_cast<char>(run));
    i += run;
  }
  core::write_file_atomic(file, out.str());
}

VoxelGrid load_binvox(const std::filesystem::path& file) {
  const std::string where = file.string();
  const std::string bytes = core::read_file(file);
  std::istringstream in(bytes);
  std::string line;
  if (!std::getline(in, line) || line.rfind("#binvox", 0) != 0) {
    throw InputError(where, "header", "a binvox file starting with '#binvox'");
  }
  int dims[3] = {0, 0, 0};
  GridFrame frame;
  double scale = 0;
  bool have_dim = false, have_data = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "dim") {
      have_dim = bool(ls >> dims[0] >> dims[1] >> dims[2]);
    } else if (key == "translate") {
      if (!(ls >> frame.origin.x() >> frame.origin.y() >> frame.origin.z())) {
        throw InputError(where, "translate", "three numbers");
      }
    } else if (key == "scale") {
      if (!(ls >> scale) || !(scale > 0)) throw InputError(where, "scale", "a positive number");
    } else if (key == "data") {
      have_data = true;
      break;
    } else {
      throw InputError(where, "header line '" + line + "'", "dim, translate, scale or data");
    }
  }
  if (!have_dim || dims[0] < 1 || dims[0] > kMaxBinvoxSide || dims[1] != dims[0] ||
      dims[2] != dims[0]) {
    throw InputError(where, "dim",
                     fmt::format("a cubic grid 'dim n n n' with 1 <= n <= {}", kMaxBinvoxSide));
  }
  if (!have_data) throw InputError(where, "data", "a 'data' line after the header");
  const int n = dims[0];
  // Runs hold at most 255 voxels in 2 bytes: a grid the data cannot fill is refused before
  // anything is allocated for it.
  const auto at = in.tellg();  // -1 when the 'data' line ended the file
  const std::uint64_t voxels = std::uint64_t(n) * n * n, need = (voxels + 254) / 255 * 2,
                      left = at < 0 ? 0 : bytes.size() - static_cast<std::size_t>(at);
  if (left < need)
    throw InputError(
        where, "data",
        fmt::format("at least {} bytes of runs for {}^3 voxels (the file has {})", need, n, left));
  frame.n = n;
  frame.voxel_size = (scale > 0 ? scale : 1.0) / n;
  VoxelGrid grid(frame);
  const std::size_t total = grid.occupancy.size();
  std::vector<std::uint8_t> linear;
  linear.reserve(total);
  char pair[2];
  while (linear.size() < total && in.read(pair, 2)) {
    const auto value = static_cast<std::uint8_t>(pair[0]);
    const auto run = static_cast<std::uint8_t>(pair[1]);
    if (value > 1) throw InputError(where, "data", "run values 0 or 1");
    if (linear.size() + run > total) break;
    linear.insert(linear.end(), run, value);
  }
  if (linear.size() != total) {
    throw InputError(where, "data", std::to_string(total) + " voxels (file is truncated or long)");
  }
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z)
        grid.occupancy[grid.index(x, y, z)] = linear[binvox_index(x, y, z, n)];
  return grid;
}

}  // namespace tograsp::geometry
