#pragma once
// A view's points and normals on disk as a lossless 16-bit PNG (docs/formats.md): 2 rows of N
// pixels, 3 channels; row 0 the points as round((v + kPointsRange) / kPointsStep), row 1 the unit
// normals as round((n + 1) * 32767.5). Written by `stability views` beside each view's grid and
// read by TOG-S's fine branch: a 20 micrometre step, far below the 2 mm of its cells.
#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace tograsp::dataset {

inline constexpr double kPointsRange = 0.65, kPointsStep = 0.00002;  // m: +-0.65 m in 20 um

// Throws InputError for a point outside +-kPointsRange, a normal that is not finite, or
// sizes that differ; IoError when the file cannot be written (atomically).
void write_points_png(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& points,
                      const std::vector<Eigen::Vector3d>& normals);
// Throws InputError naming the file for one that is missing, over-size (core::read_image's
// caps), not a 16-bit 3-channel PNG of 2 rows, or whose normals are not unit within 1e-3.
void read_points_png(const std::filesystem::path& file, std::vector<Eigen::Vector3d>& points,
                     std::vector<Eigen::Vector3d>& normals);

}  // namespace tograsp::dataset
