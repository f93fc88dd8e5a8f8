#include "tograsp/robot/view.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/auto_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <tuple>

#include "tograsp/core/config.hpp"
#include "tograsp/core/declared.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"

namespace tograsp::robot {

namespace fs = std::filesystem;
using core::InputError;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

View empty_view(const render::Camera& camera) {
  View v;
  v.camera = camera;
  v.rgb = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(128, 128, 128));
  v.points = cv::Mat(camera.height, camera.width, CV_32FC3, cv::Scalar(kNaN, kNaN, kNaN));
  return v;
}

// The pinhole that best maps the organised grid's points to their pixels: u = fx x / z + cx,
// v = fy y / z + cy, each a linear least-squares fit.
render::Camera fit_camera(const cv::Mat& points, const std::string& where) {
  std::vector<double> xs, us, ys, vs;
  for (int r = 0; r < points.rows; r += 2)
    for (int c = 0; c < points.cols; c += 2) {
      const auto& p = points.at<cv::Vec3f>(r, c);
      if (!std::isfinite(p[2]) || p[2] <= 0) continue;
      xs.push_back(p[0] / p[2]), us.push_back(c), ys.push_back(p[1] / p[2]), vs.push_back(r);
    }
  if (xs.size() < 100)
    throw InputError(where, "points", "at least 100 finite points to fit the intrinsics");
  auto fit = [](const std::vector<double>& a, const std::vector<double>& b) {
    Eigen::MatrixX2d A(a.size(), 2);
    Eigen::VectorXd y(b.size());
    for (std::size_t i = 0; i < a.size(); ++i) A(i, 0) = a[i], A(i, 1) = 1, y(i) = b[i];
    return Eigen::Vector2d(A.colPivHouseholderQr().solve(y));
  };
  const Eigen::Vector2d fu = fit(xs, us), fv = fit(ys, vs);
  render::Camera cam;
  cam.fx = fu(0), cam.cx = fu(1), cam.fy = fv(0), cam.cy = fv(1);
  cam.width = points.cols, cam.height = points.rows;
  if (!(cam.fx > 0 && cam.fy > 0))
    throw InputError(where, "points", "an organised grid a pinhole camera could have seen");
  return cam;
}

bool finite_point(const cv::Vec3f& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// Applies `f` to every finite point of a CV_32FC3 matrix.
template <class F>
void for_finite(const cv::Mat& points, F&& f) {
  for (int r = 0; r < points.rows; ++r)
    for (int c = 0; c < points.cols; ++c)
      if (const auto& p = points.at<cv::Vec3f>(r, c); finite_point(p))
        f(Eigen::Vector3d(p[0], p[1], p[2]));
}

// Points (and normals, turned alone) moved from the frame T's poses are in into T's own.
void into_frame(const geometry::Pose& T, cv::Mat& points, cv::Mat& normals) {
  const Eigen::Matrix3f R = T.linear().transpose().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (int r = 0; r < points.rows; ++r)
    for (int c = 0; c < points.cols; ++c) {
      auto& p = points.at<cv::Vec3f>(r, c);
      if (finite_point(p)) {
        const Eigen::Vector3f q = R * (Eigen::Vector3f(p[0], p[1], p[2]) - t);
        p = cv::Vec3f(q.x(), q.y(), q.z());
      }
      if (normals.empty()) continue;
      auto& n = normals.at<cv::Vec3f>(r, c);
      const Eigen::Vector3f m = R * Eigen::Vector3f(n[0], n[1], n[2]);
      n = cv::Vec3f(m.x(), m.y(), m.z());
    }
}

// A pinhole at the cloud's origin looking along +z whose image holds every point in front of it,
// with about one point per pixel over the points' angular extent (a finer grid would leave the
// organised steps holes between neighbours). Needs 95 % of the finite points in front (z > 0).
// `visible`: the share of them expected to be seen (an object scan hides its far side);
// `margin`: the image's border beyond the points, as a share of their extent.
render::Camera viewpoint_camera(const cv::Mat& points, const std::string& where, double visible,
                                double margin) {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  std::size_t front = 0, finite = 0;
  for_finite(points, [&](const Eigen::Vector3d& p) {
    ++finite;
    if (!(p.z() > 1e-6)) return;
    ++front;
    const double u = p.x() / p.z(), v = p.y() / p.z();
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  });
  if (front < 100 || front < 0.95 * static_cast<double>(finite))
    throw InputError(where, "points",
                     fmt::format("an unorganised cloud seen from its origin, with at least 95 % of "
                                 "its points in front of it (z > 0; here {} of {}), or "
                                 "--intrinsics for the camera that took it",
                                 front, finite));
  double su = std::max(u1 - u0, 1e-3), sv = std::max(v1 - v0, 1e-3);
  const double f = std::min(std::sqrt(visible * static_cast<double>(front) / (su * sv)),
                            1600.0 / std::max(su, sv) / (1 + 2 * margin));
  u0 -= margin * su, v0 -= margin * sv, su *= 1 + 2 * margin, sv *= 1 + 2 * margin;
  render::Camera cam;
  cam.fx = cam.fy = f;
  cam.width = static_cast<int>(std::ceil(f * su)) + 3;
  cam.height = static_cast<int>(std::ceil(f * sv)) + 3;
  cam.cx = 1 - f * u0, cam.cy = 1 - f * v0;
  return cam;
}

// A camera for a scan that surrounds its origin (an object scanned alone, no viewpoint): it
// looks at the points' centroid along their axis of least spread, the view that shows most of
// the object, from twice its size plus 20 cm; the image's up is the axis of most spread.
geometry::Pose scan_viewpoint(const cv::Mat& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d box;
  int n = 0;
  for_finite(points, [&](const Eigen::Vector3d& p) { mean += p, box.extend(p), ++n; });
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for_finite(points, [&](const Eigen::Vector3d& p) { cov += (p - mean) * (p - mean).transpose(); });
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  Eigen::Vector3d z = pca.eigenvectors().col(0), up = pca.eigenvectors().col(2);
  if (z.z() < 0) z = -z;  // a fixed sign, so that the same scan gives the same view
  if (up.z() < 0 && std::abs(up.z()) > 1e-6) up = -up;
  const Eigen::Vector3d y = -(up - up.dot(z) * z).normalized(), x = y.cross(z);
  geometry::Pose T = geometry::Pose::Identity();
  T.linear() << x, y, z;
  T.translation() = mean - z * (2 * box.sizes().norm() + 0.2);
  return T;
}

// Each pixel with a positive, finite depth (CV_64F, metres) back-projected through `camera`.
View back_project(const cv::Mat& depth, const cv::Mat& rgb, const render::Camera& camera) {
  View v = empty_view(camera);
  v.rgb = rgb;
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) {
      const double z = depth.at<double>(r, c);
      if (!std::isfinite(z) || z <= 0) continue;
      v.points.at<cv::Vec3f>(r, c) =
          cv::Vec3f(static_cast<float>((c - camera.cx) / camera.fx * z),
                    static_cast<float>((r - camera.cy) / camera.fy * z), static_cast<float>(z));
    }
  return v;
}

}  // namespace

int View::valid_points() const {
  int n = 0;
  for (int r = 0; r < points.rows; ++r)
    for (int c = 0; c < points.cols; ++c) n += std::isfinite(points.at<cv::Vec3f>(r, c)[2]);
  return n;
}

Intrinsics load_intrinsics(const fs::path& yaml) {
  const auto cfg = core::Config::load(yaml);
  cfg.check_keys({"fx", "fy", "cx", "cy", "width", "height", "depth_scale"});
  Intrinsics k;
  auto& c = k.camera;
  c.fx = cfg.get<double>("fx"), c.fy = cfg.get<double>("fy");
  c.cx = cfg.get<double>("cx"), c.cy = cfg.get<double>("cy");
  c.width = cfg.get<int>("width"), c.height = cfg.get<int>("height");
  k.depth_scale = cfg.get_or<double>("depth_scale", 1e-3);
  const std::string f = yaml.string();
  if (!(c.fx > 0) || !(c.fy > 0)) throw InputError(f, "fx, fy", "positive focal lengths (pixels)");
  if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384)
    throw InputError(f, "width, height", "image sizes between 1 and 16384 pixels");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) throw InputError(f, "cx, cy", "finite values");
  if (!(k.depth_scale > 0)) throw InputError(f, "depth_scale", "a positive number of metres");
  return k;
}

void save_intrinsics(const Intrinsics& k, const fs::path& yaml) {
  const auto& c = k.camera;
  core::write_file_atomic(yaml,
                          fmt::format("fx: {}\nfy: {}\ncx: {}\ncy: {}\nwidth: {}\nheight: "
                                      "{}\ndepth_scale: {}\n",
                                      c.fx, c.fy, c.cx, c.cy, c.width, c.height, k.depth_scale));
}

View load_cloud(const fs::path& file, const Intrinsics* intrinsics) {
  const std::string where = file.string();
  if (!fs::is_regular_file(file)) throw InputError(where, "", "an existing PCD or PLY file");
  const auto ext = file.extension().string();
  if (ext != ".pcd" && ext != ".ply") throw InputError(where, "extension", ".pcd or .ply");
  // PCL crashes on some malformed headers and allocates whatever a header declares.
  if (ext == ".ply")
    core::check_ply_header(file, core::kMaxCloudPoints);
  else
    core::check_pcd_header(file);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  bool ok = false;
  try {
    ok = (ext == ".pcd" ? pcl::io::loadPCDFile(file.string(), blob, origin, orientation)
                        : pcl::io::load(file.string(), blob)) >= 0;
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok || blob.width * blob.height == 0)
    throw InputError(where, "", "a readable, non-empty PCD or PLY point cloud");
  // PCL can return a cloud whose data is shorter than its points, or without x, y and z (a
  // PLY whose header lies, found by fuzz/): its conversions then read past the data.
  const auto has_float = [&](const char* name) {
    for (const auto& f : blob.fields)
      if (f.name == name && f.datatype == pcl::PCLPointField::FLOAT32 && f.count >= 1 &&
          std::uint64_t{f.offset} + 4 <= blob.point_step)
        return true;
    return false;
  };
  if (!has_float("x") || !has_float("y") || !has_float("z") ||
      std::uint64_t{blob.point_step} * blob.width > blob.row_step ||
      std::uint64_t{blob.row_step} * blob.height > blob.data.size())
    throw InputError(where, "points", "float x, y and z fields and data for every point");
  const double qn = orientation.coeffs().norm();
  if (!origin.head<3>().allFinite() || origin.head<3>().norm() > 1e3 || !(std::abs(qn - 1) < 0.01))
    throw InputError(where, "VIEWPOINT",
                     "a finite translation within 1 km and a unit quaternion (w x y z)");
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(blob, xyz);
  Cloud cloud;
  cloud.points = cv::Mat(static_cast<int>(blob.height), static_cast<int>(blob.width), CV_32FC3);
  for (std::size_t i = 0; i < xyz.size(); ++i)
    cloud.points.at<cv::Vec3f>(static_cast<int>(i)) = cv::Vec3f(xyz[i].x, xyz[i].y, xyz[i].z);
  bool has_colour = false;
  for (const auto& f : blob.fields) has_colour |= f.name == "rgb" || f.name == "rgba";
  if (has_colour) {
    pcl::PointCloud<pcl::PointXYZRGB> rgb;
    pcl::fromPCLPointCloud2(blob, rgb);
    cloud.colours = cv::Mat(cloud.points.size(), CV_8UC3);
    for (std::size_t i = 0; i < rgb.size(); ++i)
      cloud.colours.at<cv::Vec3b>(static_cast<int>(i)) = cv::Vec3b(rgb[i].b, rgb[i].g, rgb[i].r);
  }
  cloud.T_input_sensor.linear() = orientation.cast<double>().normalized().toRotationMatrix();
  cloud.T_input_sensor.translation() = origin.head<3>().cast<double>();
  return view_of_cloud(cloud, intrinsics, where);
}

View view_of_cloud(const Cloud& in, const Intrinsics* intrinsics, const std::string& where) {
  if (in.points.empty() || in.points.type() != CV_32FC3)
    throw InputError(where, "points", "a non-empty array of float 3-vectors");
  if (in.points.total() > core::kMaxCloudPoints)
    throw InputError(where, "points", fmt::format("at most {} points", core::kMaxCloudPoints));
  for (const auto& [m, name, type] :
       {std::tuple{&in.colours, "colours", CV_8UC3}, std::tuple{&in.normals, "normals", CV_32FC3}})
    if (!m->empty() && (m->type() != type || m->size() != in.points.size()))
      throw InputError(
          where, name,
          fmt::format("one {} per point", type == CV_8UC3 ? "8-bit colour" : "normal"));
  const geometry::Pose& T_input_sensor = in.T_input_sensor;
  const Eigen::Matrix3d R = T_input_sensor.linear();
  if (!T_input_sensor.matrix().allFinite() || T_input_sensor.translation().norm() > 1e3 ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-4) || R.determinant() < 0)
    throw InputError(where, "viewpoint", "a rigid pose (a rotation and a translation within 1 km)");
  cv::Mat points = in.points.clone(), normals = in.normals.clone();
  // The viewpoint is the sensor's pose in the points' frame: work in the sensor's.
  geometry::Pose T_input_camera = T_input_sensor;
  const bool viewpoint = !T_input_sensor.isApprox(geometry::Pose::Identity());
  if (viewpoint) into_frame(T_input_sensor, points, normals);
  int behind = 0, front = 0, finite = 0;
  for_finite(points,
             [&](const Eigen::Vector3d& p) { ++finite, behind += p.z()<0, front += p.z()> 0; });
  if (finite == 0) throw InputError(where, "points", "at least one finite point");
  const bool scan = points.rows == 1 && !intrinsics && !viewpoint && front < 0.95 * finite &&
                    behind < 0.95 * finite;
  const bool gl = !scan && behind > finite / 2;
  if (gl) {
    spdlog::info("{}: most points have z < 0: read as an OpenGL camera frame (x right, y up)",
                 where);
    geometry::Pose flip = geometry::Pose::Identity();
    flip.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
    into_frame(flip, points, normals);
    T_input_camera.linear() *= flip.linear();
  }
  if (scan) {
    T_input_camera = scan_viewpoint(points);
    into_frame(T_input_camera, points, normals);
    const Eigen::Vector3d at = T_input_camera.translation();
    spdlog::info(
        "{}: unorganised, no viewpoint, points on every side of the origin: an object scan, seen "
        "from ({:.2f}, {:.2f}, {:.2f}) m along its thinnest axis",
        where, at.x(), at.y(), at.z());
  }
  auto colour = [&](int i) {
    return in.colours.empty() ? cv::Vec3b(160, 160, 160) : in.colours.at<cv::Vec3b>(i);
  };
  const cv::Vec3f none(kNaN, kNaN, kNaN);

  View v;
  if (points.rows > 1) {
    for (int i = 0; i < static_cast<int>(points.total()); ++i) {
      auto& p = points.at<cv::Vec3f>(i);
      if (!finite_point(p) || !(p[2] > 0)) p = none;
    }
    render::Camera cam = intrinsics ? intrinsics->camera : fit_camera(points, where);
    if (cam.width != points.cols || cam.height != points.rows)
      throw InputError(where, "width, height",
                       fmt::format("the intrinsics' size {} x {} for an organised {} x {} cloud",
                                   cam.width, cam.height, points.cols, points.rows));
    v = empty_view(cam);
    v.points = points;
    v.normals = normals;
    for (int i = 0; i < static_cast<int>(points.total()); ++i) v.rgb.at<cv::Vec3b>(i) = colour(i);
  } else {
    const render::Camera cam =
        intrinsics ? intrinsics->camera
                   : viewpoint_camera(points, where, scan ? 0.5 : 1.0, scan ? 0.5 : 0.0);
    if (!intrinsics)
      spdlog::info(
          "{}: unorganised, no --intrinsics: projected through a {} x {} pinhole at the "
          "cloud's origin (f = {:.0f} px)",
          where, cam.width, cam.height, cam.fx);
    v = empty_view(cam);
    if (!normals.empty()) v.normals = cv::Mat(cam.height, cam.width, CV_32FC3, none);
    // Each point into its pixel, the nearest kept (a z-buffer).
    for (int i = 0; i < points.cols; ++i) {
      const auto& p = points.at<cv::Vec3f>(i);
      if (!finite_point(p) || !(p[2] > 0)) continue;
      const auto uv = v.camera.project(Eigen::Vector3d(p[0], p[1], p[2]));
      const int c = static_cast<int>(std::lround(uv.x())),
                r = static_cast<int>(std::lround(uv.y()));
      if (c < 0 || r < 0 || c >= v.camera.width || r >= v.camera.height) continue;
      auto& q = v.points.at<cv::Vec3f>(r, c);
      if (std::isfinite(q[2]) && q[2] <= p[2]) continue;
      q = p;
      v.rgb.at<cv::Vec3b>(r, c) = colour(i);
      if (!normals.empty()) v.normals.at<cv::Vec3f>(r, c) = normals.at<cv::Vec3f>(i);
    }
  }
  if (v.valid_points() == 0) throw InputError(where, "points", "at least one finite point");
  v.T_input_camera = T_input_camera;
  return v;
}

View load_depth(const fs::path& depth, const fs::path& rgb, const Intrinsics& k) {
  const cv::Mat d = core::read_image(depth, cv::IMREAD_ANYDEPTH);
  const cv::Mat colour = core::read_image(rgb, cv::IMREAD_COLOR);
  return view_of_depth(d, colour, k, depth.string(), rgb.string());
}

View view_of_depth(const cv::Mat& d, const cv::Mat& colour, const Intrinsics& k,
                   const std::string& depth_name, const std::string& rgb_name) {
  if (d.channels() != 1 || (d.depth() != CV_16U && d.depth() != CV_32F))
    throw InputError(depth_name, "type", "one channel, 16-bit integer or 32-bit float");
  if (colour.type() != CV_8UC3) throw InputError(rgb_name, "type", "8-bit colour (3 channels)");
  const auto& cam = k.camera;
  for (const auto& [m, f] : {std::pair{&d, &depth_name}, std::pair{&colour, &rgb_name}})
    if (m->cols != cam.width || m->rows != cam.height)
      throw InputError(*f, "size",
                       fmt::format("{} x {} as in the intrinsics (it is {} x {})", cam.width,
                                   cam.height, m->cols, m->rows));
  cv::Mat metres;
  d.convertTo(metres, CV_64F, d.depth() == CV_16U ? k.depth_scale : 1.0);
  View v = back_project(metres, colour, cam);
  if (v.valid_points() == 0) throw InputError(depth_name, "depth", "at least one pixel > 0");
  return v;
}

View view_of_frame(const render::Frame& frame, const render::Camera& camera) {
  // The renderer puts pixel centres at c + 0.5; OpenCV and AprilTag at c.
  render::Camera cam = camera;
  cam.cx -= 0.5, cam.cy -= 0.5;
  cam.T_world_camera = geometry::Pose::Identity();
  cv::Mat metres;
  frame.depth.convertTo(metres, CV_64F);
  return back_project(metres, frame.rgb.clone(), cam);
}

void save_depth_png(const View& view, const fs::path& png) {
  cv::Mat d(view.points.rows, view.points.cols, CV_16U, cv::Scalar(0));
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) {
      const float z = view.points.at<cv::Vec3f>(r, c)[2];
      if (std::isfinite(z))
        d.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(std::lround(z * 1000));
    }
  core::write_png(png, d);
}

}  // namespace tograsp::robot
