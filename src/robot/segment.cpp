#include "tograsp/robot/segment.hpp"

#include <fmt/format.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <spdlog/spdlog.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/core/progress.hpp"

namespace tograsp::robot {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;
using core::InputError;
using Eigen::Vector3d;

Box parse_box(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) v.clear(), v.resize(7);
    } catch (const std::exception&) {
      v.resize(7);
      break;
    }
  }
  if (v.size() != 6)
    throw InputError(what, text, "six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  Box b{Vector3d(v[0], v[1], v[2]), Vector3d(v[3], v[4], v[5])};
  if (!(b.min.array() < b.max.array()).all())
    throw InputError(what, text, "each minimum below its maximum");
  return b;
}

namespace {

PclCloud::Ptr to_cloud(const std::vector<Vector3d>& pts) {
  PclCloud::Ptr c(new PclCloud);
  c->reserve(pts.size());
  for (const auto& p : pts) c->emplace_back(p.x(), p.y(), p.z());
  return c;
}

// Signed distance of `p` from `plane` (n.x + d = 0), positive on the camera's side.
double height(const Eigen::Vector4d& plane, const Vector3d& p) {
  return plane.head<3>().dot(p) + plane[3];
}

struct Surfaces {
  std::optional<Eigen::Vector4d> table;  // n.x + d = 0, n towards the camera
  std::vector<Eigen::Vector4d> large;    // the other planes wider than any object: walls
};

// The plane the object stands on (RANSAC on a 1 cm voxel copy): of the view's large planes (up
// to three, each >= 10 % of the points), with a tag the one through it (only planes within 10
// degrees of its face are sought), else the nearest to the camera with things standing on it
// (at least 10 voxels 1-30 cm above it, on none of the planes, with at least 10 of
// the plane's voxels 2 cm or more outside their bounding box). A wall behind the table is large too
// but farther; the faces of an object scanned alone, or a plane through the side of one, have
// nothing of their own in front, or no more than themselves. No table when no plane qualifies. The
// other planes whose inliers span more than 40 cm are walls and floors, never the object.
Surfaces support_planes(const std::vector<Vector3d>& pts, const std::optional<geometry::Pose>& tag,
                        double threshold) {
  const auto all = to_cloud(pts);
  PclCloud::Ptr sparse(new PclCloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(all);
  grid.setLeafSize(0.01f, 0.01f, 0.01f);
  grid.filter(*sparse);
  Surfaces out;
  if (sparse->size() < 10) return out;
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(threshold);
  sac.setMaxIterations(500);
  if (tag) {
    sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setAxis(tag->linear().col(2).cast<float>());
    sac.setEpsAngle(10 * M_PI / 180);
  } else {
    sac.setModelType(pcl::SACMODEL_PLANE);
  }
  std::vector<Eigen::Vector4d> planes;
  std::vector<std::vector<Vector3d>> members;  // each plane's inliers
  PclCloud::Ptr rest(new PclCloud(*sparse));
  for (int k = 0; k < 3 && rest->size() >= 10; ++k) {
    sac.setInputCloud(rest);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeff;
    sac.segment(inliers, coeff);
    if (inliers.indices.size() < sparse->size() / 10 || coeff.values.size() != 4) break;
    Eigen::Vector4d plane(coeff.values[0], coeff.values[1], coeff.values[2], coeff.values[3]);
    plane /= plane.head<3>().norm();
    if (plane[3] < 0) plane = -plane;  // the camera (origin) on the positive side
    planes.push_back(plane);
    std::vector<bool> used(rest->size(), false);
    members.emplace_back();
    for (const int i : inliers.indices) {
      used[static_cast<std::size_t>(i)] = true;
      members.back().push_back(
          (*rest)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>());
    }
    PclCloud::Ptr next(new PclCloud);
    for (std::size_t i = 0; i < rest->size(); ++i)
      if (!used[i]) next->push_back((*rest)[i]);
    rest = next;
  }
  int table = -1;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (tag) {
      const double off = std::abs(height(planes[k], tag->translation()));
      if (off < 0.03 && (table < 0 || off < std::abs(height(planes[table], tag->translation()))))
        table = static_cast<int>(k);
      continue;
    }
    int standing = 0;
    Eigen::AlignedBox3d things;
    for (const auto& q : *sparse) {
      const Vector3d p = q.getVector3fMap().cast<double>();
      const double h = height(planes[k], p);
      if (!(h > 0.01 && h < 0.3)) continue;
      bool on_a_plane = false;
      for (const auto& other : planes)
        on_a_plane = on_a_plane || std::abs(height(other, p)) < threshold;
      if (!on_a_plane) ++standing, things.extend(p);
    }
    if (standing < 10) continue;
    // A table reaches past what stands on it; the far side of an object scanned alone does not.
    things.extend(things.min() - Vector3d::Constant(0.02));
    things.extend(things.max() + Vector3d::Constant(0.02));
    int beyond = 0;
    for (const auto& p : members[k]) beyond += !things.contains(p);
    if (beyond >= 10 && (table < 0 || planes[k][3] < planes[table][3])) table = static_cast<int>(k);
  }
  for (std::size_t k = 0; k < planes.size(); ++k) {
    Eigen::AlignedBox3d box;
    for (const auto& p : members[k]) box.extend(p);
    if (static_cast<int>(k) == table)
      out.table = planes[k];
    else if (box.sizes().maxCoeff() > 0.4)
      out.large.push_back(planes[k]);
  }
  return out;
}

}  // namespace

Segmentation segment_object(const View& view, const std::optional<geometry::Pose>& T_camera_tag,
                            const std::optional<Box>& roi, const SegmentOptions& o,
                            const std::string& where) {
  Segmentation s;
  std::vector<Vector3d> pts;
  std::vector<int> pix;
  for (int r = 0; r < view.points.rows; ++r)
    for (int c = 0; c < view.points.cols; ++c) {
      const auto& p = view.points.at<cv::Vec3f>(r, c);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      pts.emplace_back(p[0], p[1], p[2]);
      pix.push_back(r * view.points.cols + c);
    }
  s.counts.valid = static_cast<int>(pts.size());
  if (pts.empty()) throw InputError(where, "points", "a view with finite points");

  std::vector<std::pair<std::string, double>> seconds;
  core::LapTimer timer(seconds);
  const Surfaces surfaces = support_planes(pts, T_camera_tag, o.plane_threshold);
  timer.lap("planes");
  if (surfaces.table) s.table = *surfaces.table, s.has_table = true;
  if (T_camera_tag) s.rest_height = std::max(0.0, o.tag_box.min.z());
  const geometry::Pose T_tag_camera =
      T_camera_tag ? T_camera_tag->inverse() : geometry::Pose::Identity();
  std::vector<Vector3d> kept;
  std::vector<int> kept_pix;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const bool in =
        T_camera_tag ? o.tag_box.contains(T_tag_camera * pts[i]) : (!roi || roi->contains(pts[i]));
    if (!in) continue;
    ++s.counts.cropped;
    bool surface = s.has_table && height(s.table, pts[i]) < o.min_height;
    for (const auto& wall : surfaces.large)
      surface = surface || std::abs(height(wall, pts[i])) < o.plane_threshold;
    if (surface) {
      ++s.counts.table;
      continue;
    }
    kept.push_back(pts[i]), kept_pix.push_back(pix[i]);
  }
  const std::string box_name = T_camera_tag ? "the box beside the tag (tag frame)"
                               : roi        ? "--roi"
                                            : "the view";
  if (static_cast<int>(kept.size()) < o.min_points)
    throw InputError(where, "object points",
                     fmt::format("at least {} points above the table in {} ({} in it, {} table)",
                                 o.min_points, box_name, s.counts.cropped, s.counts.table));

  // Statistical outliers (flying pixels at depth edges), then the largest cluster.
  auto cloud = to_cloud(kept);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(o.outlier_neighbours);
  sor.setStddevMulThresh(o.outlier_std);
  pcl::Indices inlier_idx;
  sor.filter(inlier_idx);
  timer.lap("outliers");
  s.counts.outliers = static_cast<int>(kept.size() - inlier_idx.size());
  PclCloud::Ptr clean(new PclCloud);
  pcl::copyPointCloud(*cloud, inlier_idx, *clean);
  // The clusters of the points are those of their 4 mm voxels' centroids (a third of the
  // tolerance, so that a voxel's points always join): on dense clouds a point has hundreds of
  // neighbours within the tolerance, a centroid a few dozen, and clustering ran 10x longer.
  // Radius searches unsorted: a cluster is a set. The voxels are hashed here: PCL's VoxelGrid
  // keeps a leaf layout as large as the view's bounding box in voxels (a gigabyte for a room).
  const double leaf = o.cluster_tolerance / 3;
  std::unordered_map<std::int64_t, int> voxel_at;
  std::vector<int> voxel_of(clean->size());
  std::vector<Vector3d> sums;
  std::vector<int> sizes;
  for (std::size_t i = 0; i < clean->size(); ++i) {
    const Eigen::Vector3f& p = (*clean)[i].getVector3fMap();
    std::int64_t key = 0;
    for (int a = 0; a < 3; ++a)  // 21 bits an axis: +-4 km at 4 mm
      key = (key << 21) | (static_cast<std::int64_t>(std::floor(p[a] / leaf)) & 0x1FFFFF);
    const auto [it, fresh] = voxel_at.emplace(key, static_cast<int>(sums.size()));
    if (fresh) sums.emplace_back(Vector3d::Zero()), sizes.push_back(0);
    voxel_of[i] = it->second;
    sums[static_cast<std::size_t>(it->second)] += p.cast<double>();
    ++sizes[static_cast<std::size_t>(it->second)];
  }
  PclCloud::Ptr centroids(new PclCloud);
  for (std::size_t v = 0; v < sums.size(); ++v) {
    const Eigen::Vector3f c = (sums[v] / sizes[v]).cast<float>();
    centroids->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>(false));
  tree->setInputCloud(centroids);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(o.cluster_tolerance);
  ec.setMinClusterSize(1);
  ec.setSearchMethod(tree);
  ec.setInputCloud(centroids);
  std::vector<pcl::PointIndices> voxel_clusters;
  ec.extract(voxel_clusters);
  std::vector<int> cluster_of_voxel(centroids->size(), -1);
  for (std::size_t c = 0; c < voxel_clusters.size(); ++c)
    for (const int v : voxel_clusters[c].indices)
      cluster_of_voxel[static_cast<std::size_t>(v)] = static_cast<int>(c);
  std::vector<pcl::PointIndices> clusters(voxel_clusters.size());
  for (std::size_t i = 0; i < clean->size(); ++i)
    clusters[static_cast<std::size_t>(cluster_of_voxel[static_cast<std::size_t>(voxel_of[i])])]
        .indices.push_back(static_cast<int>(i));
  std::stable_sort(clusters.begin(), clusters.end(), [](const auto& x, const auto& y) {
    return x.indices.size() > y.indices.size();
  });
  timer.lap("clusters");
  if (clusters.empty() || static_cast<int>(clusters[0].indices.size()) < o.min_points)
    throw InputError(where, "object points",
                     fmt::format("a cluster of at least {} points in {}", o.min_points, box_name));
  for (const auto& c : clusters) s.clusters += static_cast<int>(c.indices.size()) >= o.min_points;
  if (o.cluster_rank < 0 || o.cluster_rank >= s.clusters)
    throw InputError(where, "cluster " + std::to_string(o.cluster_rank),
                     fmt::format("a rank below the {} clusters of at least {} points in {}",
                                 s.clusters, o.min_points, box_name));
  const auto& best = clusters[static_cast<std::size_t>(o.cluster_rank)].indices;
  s.counts.other_clusters = static_cast<int>(clean->size() - best.size());
  PclCloud::Ptr object(new PclCloud);
  pcl::copyPointCloud(*clean, best, *object);
  for (const int i : best) {
    const int k = inlier_idx[static_cast<std::size_t>(i)];
    s.points.push_back(kept[static_cast<std::size_t>(k)]);
    s.pixels.push_back(kept_pix[static_cast<std::size_t>(k)]);
  }
  s.counts.object = static_cast<int>(s.points.size());
  const int w = view.points.cols, h = view.points.rows;
  for (const int p : s.pixels)
    s.touches_border =
        s.touches_border || p % w == 0 || p % w == w - 1 || p / w == 0 || p / w == h - 1;

  // The cloud's own normals where it has them (turned towards the camera); estimated for the
  // rest, and only when there is a rest.
  s.normals.assign(s.points.size(), Vector3d::Constant(std::nan("")));
  bool estimate = view.normals.empty();
  for (std::size_t i = 0; i < s.points.size() && !view.normals.empty(); ++i) {
    const auto& g = view.normals.at<cv::Vec3f>(s.pixels[i]);
    const Vector3d m(g[0], g[1], g[2]);
    if (m.allFinite() && m.norm() > 0.5)
      s.normals[i] = (m.dot(s.points[i]) > 0 ? -m : m).normalized();
    else
      estimate = true;
  }
  if (estimate) {
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(core::default_threads());
    ne.setInputCloud(object);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(o.normal_neighbours);
    ne.setViewPoint(0, 0, 0);  // the camera: normals face it
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    for (std::size_t i = 0; i < normals.size(); ++i) {
      if (s.normals[i].allFinite()) continue;
      const Vector3d n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
      s.normals[i] =
          n.allFinite() && n.norm() >= 0.5 ? n.normalized() : Vector3d(-s.points[i].normalized());
    }
  }
  timer.lap("normals");

  // The principal axis of the points in the table plane (z = the tag's face or the table).
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : s.points) mean += p;
  mean /= static_cast<double>(s.points.size());
  const Vector3d z = T_camera_tag  ? Vector3d(T_camera_tag->linear().col(2))
                     : s.has_table ? Vector3d(s.table.head<3>())
                                   : Vector3d(-mean.normalized());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : s.points) {
    const Vector3d q = (p - mean) - (p - mean).dot(z) * z;
    cov += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  Vector3d x = pca.eigenvectors().col(2);
  x = (x - x.dot(z) * z).normalized();
  if (T_camera_tag) {
    // The object stands in its canonical orientation beside the tag, give or take the placing:
    // an elongated footprint's axis corrects the yaw, the sign nearest the tag's x.
    s.T_camera_object = *T_camera_tag;
    const Vector3d tag_x = T_camera_tag->linear().col(0);
    if (pca.eigenvalues()(2) > o.elongated * pca.eigenvalues()(1) &&
        std::abs(x.dot(tag_x)) > std::cos(o.max_yaw_deg * M_PI / 180)) {
      if (x.dot(tag_x) < 0) x = -x;
      s.T_camera_object.linear() << x, z.cross(x), z;
    }
  } else if (!s.has_table && o.main_axis == 2) {
    Eigen::Matrix3d cov3 = Eigen::Matrix3d::Zero();
    for (const auto& p : s.points) cov3 += (p - mean) * (p - mean).transpose();
    Vector3d up = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov3).eigenvectors().col(2);
    if (up.y() > 0) up = -up;  // the camera's y points down the image
    const Vector3d toward = (z - z.dot(up) * up).normalized();
    s.T_camera_object.linear() << toward, up.cross(toward), up;
    s.T_camera_object.translation() = mean;
  } else {
    s.T_camera_object.linear() << x, z.cross(x), z;
    s.T_camera_object.translation() = mean;
  }
  timer.lap("frame");
  std::string split;
  for (const auto& [stage, t] : seconds) split += fmt::format(" {} {:.3f}", stage, t);
  spdlog::debug("{}: segmentation s:{}", where, split);
  return s;
}

}  // namespace tograsp::robot
