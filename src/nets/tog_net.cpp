#include "tog_net.hpp"

#include "tograsp/core/error.hpp"

namespace tograsp::nets {

using core::InputError;

// kCropX * kCropY * kCropZ points (metres, gripper frame: x closing, y along the pads, z
// approach), x fastest: from the outer faces of the open fingers, a finger width either side
// of the pads, from behind the palm's face to past the fingertips.
torch::Tensor crop_points(const grasp::Gripper& g) {
  // The fingertips reach pad_depth / 2 beyond the TCP (grasp::Gripper::boxes).
  const double hx = g.max_opening / 2 + g.finger_thickness, hy = g.finger_width,
               z1 = g.pad_depth / 2 + 0.015, z0 = z1 - g.finger_length - 0.03;
  auto p = torch::empty({kCropZ, kCropY, kCropX, 3}, torch::kFloat32);
  auto a = p.accessor<float, 4>();
  const auto at = [](double lo, double hi, int k, int n) { return lo + (hi - lo) * (k + 0.5) / n; };
  for (int z = 0; z < kCropZ; ++z)
    for (int y = 0; y < kCropY; ++y)
      for (int x = 0; x < kCropX; ++x) {
        a[z][y][x][0] = static_cast<float>(at(-hx, hx, x, kCropX));
        a[z][y][x][1] = static_cast<float>(at(-hy, hy, y, kCropY));
        a[z][y][x][2] = static_cast<float>(at(z0, z1, z, kCropZ));
      }
  return p.reshape({-1, 3});
}

// The local view of each grasp (M x K occupancies in [0, 1]): grid row[i] of `grids`
// (B x 1 x 50^3, contiguous) sampled trilinearly, 0 outside, at `crop_at` (crop_points) placed
// by g's gripper pose (grasp::gripper_pose). A plain loop: the values are inputs, not
// differentiated, and LibTorch's grid_sample spent most of its time allocating M x K x 3
// coordinates (4 000 grasps/s scored against 127 000 here, bench_tog). g is read back as
// grasp_features wrote it.
torch::Tensor sample_crop(const torch::Tensor& grids, const torch::Tensor& row,
                          const torch::Tensor& g, const torch::Tensor& crop_at) {
  const int64_t m = g.size(0), k = crop_at.size(0);
  auto values = torch::empty({m, k});
  const auto gc = g.contiguous(), rc = row.contiguous(), cc = crop_at.contiguous(),
             grids_c = grids.contiguous();
  const float* gp = gc.data_ptr<float>();
  const float* cp = cc.data_ptr<float>();
  const float* grid0 = grids_c.data_ptr<float>();
  const int64_t* rp = rc.data_ptr<int64_t>();
  float* out = values.data_ptr<float>();
  at::parallel_for(0, m, 64, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      const float* f = gp + i * kGraspFeatures;
      const Eigen::Vector3d n(f[3], f[4], f[5]);
      grasp::SurfaceGrasp s;
      s.normal = n.normalized(), s.roll = std::atan2(f[7], f[6]);
      // The pose in the grid's voxel units: p in [-1, 1] -> voxels, metres -> voxels.
      const double side = f[10] / 10, to_voxels = kGrid / side;
      s.point = (Eigen::Vector3d(f[0], f[1], f[2]) + Eigen::Vector3d::Ones()) * (kGrid / 2.0) +
                Eigen::Vector3d::Constant(-0.5);
      s.offset = f[8] * (kGrid / 2.0);
      const geometry::Pose T = grasp::gripper_pose(s);
      const Eigen::Matrix3d R = T.linear() * to_voxels;
      const float* grid = grid0 + rp[i] * kGrid * kGrid * kGrid;
      const auto at = [&](int x, int y, int z) -> float {
        if (x < 0 || y < 0 || z < 0 || x >= kGrid || y >= kGrid || z >= kGrid) return 0.f;
        return grid[(x * kGrid + y) * kGrid + z];
      };
      for (int64_t j = 0; j < k; ++j) {
        const Eigen::Vector3d u =
            T.translation() + R * Eigen::Vector3d(cp[3 * j], cp[3 * j + 1], cp[3 * j + 2]);
        const int x = static_cast<int>(std::floor(u.x())), y = static_cast<int>(std::floor(u.y())),
                  z = static_cast<int>(std::floor(u.z()));
        const float fx = static_cast<float>(u.x() - x), fy = static_cast<float>(u.y() - y),
                    fz = static_cast<float>(u.z() - z);
        const auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
        float c[8];  // corner (dx, dy, dz) at dx + 2 dy + 4 dz
        constexpr int kLast = kGrid - 1;
        if (x >= 0 && y >= 0 && z >= 0 && x < kLast && y < kLast && z < kLast) {
          const float* q = grid + (x * kGrid + y) * kGrid + z;  // all eight inside
          for (int d = 0; d < 8; ++d)
            c[d] = q[(d & 1) * kGrid * kGrid + (d >> 1 & 1) * kGrid + (d >> 2)];
        } else {
          for (int d = 0; d < 8; ++d) c[d] = at(x + (d & 1), y + (d >> 1 & 1), z + (d >> 2));
        }
        out[i * k + j] = lerp(lerp(lerp(c[0], c[1], fx), lerp(c[2], c[3], fx), fy),
                              lerp(lerp(c[4], c[5], fx), lerp(c[6], c[7], fx), fy), fz);
      }
    }
  });
  return values;
}

torch::Tensor grid_tensor(const geometry::VoxelGrid& g) {
  if (g.n() != kGrid) throw InputError("voxel grid", std::to_string(g.n()) + "^3", "a 50^3 grid");
  auto t = torch::empty({1, kGrid, kGrid, kGrid}, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (std::size_t k = 0; k < g.occupancy.size(); ++k) p[k] = g.occupancy[k];
  return t;
}

torch::Tensor drop(const torch::Tensor& x, double rate) {
  return x * (torch::rand_like(x) >= rate).to(torch::kFloat32);
}

const char* kind_name(TogKind k) {
  return k == TogKind::kTask ? "tog-t" : "tog-s";
}

GraspFeatures grasp_features(const grasp::SurfaceGrasp& g, const geometry::GridFrame& f) {
  const double side = f.n * f.voxel_size;
  const Eigen::Vector3d p = (g.point - f.origin) / side * 2 - Eigen::Vector3d::Ones();
  return {static_cast<float>(p.x()),
          static_cast<float>(p.y()),
          static_cast<float>(p.z()),
          static_cast<float>(g.normal.x()),
          static_cast<float>(g.normal.y()),
          static_cast<float>(g.normal.z()),
          static_cast<float>(std::cos(g.roll)),
          static_cast<float>(std::sin(g.roll)),
          static_cast<float>(g.offset / side * 2),
          static_cast<float>(g.offset * 10),
          static_cast<float>(side * 10)};
}

LocalView local_view(const geometry::VoxelGrid& grid, const GraspFeatures& g,
                     const grasp::Gripper& gripper) {
  const auto points = crop_points(gripper);
  const auto v =
      sample_crop(grid_tensor(grid).unsqueeze(0), torch::zeros({1}, torch::kLong),
                  torch::tensor(std::vector<float>(g.begin(), g.end())).unsqueeze(0), points)
          .contiguous();
  LocalView out;
  const auto a = points.accessor<float, 2>();
  for (int64_t k = 0; k < points.size(0); ++k) out.points.emplace_back(a[k][0], a[k][1], a[k][2]);
  out.values.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
  return out;
}

std::vector<float> drop_voxels(const std::vector<float>& occupancy, double rate,
                               std::uint64_t seed) {
  torch::manual_seed(seed);
  auto t = torch::from_blob(const_cast<float*>(occupancy.data()),
                            {static_cast<int64_t>(occupancy.size())}, torch::kFloat32);
  const auto d = drop(t, rate).contiguous();
  return {d.data_ptr<float>(), d.data_ptr<float>() + d.numel()};
}

}  // namespace tograsp::nets
