#include "tograsp/robot/view.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/transforms.h>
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

// A pinhole at the cloud's origin looking along +z whose image holds every point in front of it,
// with about one point per pixel over the points' angular extent (a finer grid would leave the
// organised steps holes between neighbours). Needs 95 % of the finite points in front (z > 0).
// `visible`: the share of them expected to be seen (an object scan hides its far side);
// `margin`: the image's border beyond the points, as a share of their extent.
render::Camera viewpoint_camera(const pcl::PointCloud<pcl::PointXYZ>& xyz, const std::string& where,
                                double visible, double margin) {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  std::size_t front = 0, finite = 0;
  for (const auto& p : xyz) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    ++finite;
    if (!(p.z > 1e-6f)) continue;
    ++front;
    const double u = p.x / p.z, v = p.y / p.z;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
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
geometry::Pose scan_viewpoint(const pcl::PointCloud<pcl::PointXYZ>& xyz) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d box;
  int n = 0;
  for (const auto& p : xyz)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      mean += p.getVector3fMap().cast<double>(), box.extend(p.getVector3fMap().cast<double>()), ++n;
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : xyz)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      const Eigen::Vector3d q = p.getVector3fMap().cast<double>() - mean;
      cov += q * q.transpose();
    }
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
View view_of_depth(const cv::Mat& depth, const cv::Mat& rgb, const render::Camera& camera) {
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
  const double qn = orientation.coeffs().norm();
  if (!origin.head<3>().allFinite() || origin.head<3>().norm() > 1e3 || !(std::abs(qn - 1) < 0.01))
    throw InputError(where, "VIEWPOINT",
                     "a finite translation within 1 km and a unit quaternion (w x y z)");
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(blob, xyz);
  // The header's viewpoint is the sensor's pose in the points' frame: work in the sensor's.
  geometry::Pose T_input_sensor = geometry::Pose::Identity();
  T_input_sensor.linear() = orientation.cast<double>().normalized().toRotationMatrix();
  T_input_sensor.translation() = origin.head<3>().cast<double>();
  const bool viewpoint = !T_input_sensor.isApprox(geometry::Pose::Identity());
  if (viewpoint)
    pcl::transformPointCloud(xyz, xyz, T_input_sensor.inverse().matrix().cast<float>());
  int behind = 0, front = 0, finite = 0;
  for (const auto& p : xyz)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      ++finite, behind += p.z<0, front += p.z> 0;
  if (finite == 0) throw InputError(where, "points", "at least one finite point");
  const bool scan = blob.height == 1 && !intrinsics && !viewpoint && front < 0.95 * finite &&
                    behind < 0.95 * finite;
  const bool gl = !scan && behind > finite / 2;
  if (gl) {
    spdlog::info("{}: most points have z < 0: read as an OpenGL camera frame (x right, y up)",
                 where);
    for (auto& p : xyz) p.y = -p.y, p.z = -p.z;
  }
  if (scan) {
    T_input_sensor = scan_viewpoint(xyz);
    pcl::transformPointCloud(xyz, xyz, T_input_sensor.inverse().matrix().cast<float>());
    const Eigen::Vector3d at = T_input_sensor.translation();
    spdlog::info(
        "{}: unorganised, no viewpoint, points on every side of the origin: an object scan, seen "
        "from ({:.2f}, {:.2f}, {:.2f}) m along its thinnest axis",
        where, at.x(), at.y(), at.z());
  }
  bool has_colour = false;
  for (const auto& f : blob.fields) has_colour |= f.name == "rgb" || f.name == "rgba";
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  if (has_colour) pcl::fromPCLPointCloud2(blob, rgb);
  auto colour = [&](std::size_t i) {
    return has_colour ? cv::Vec3b(rgb[i].b, rgb[i].g, rgb[i].r) : cv::Vec3b(160, 160, 160);
  };

  View v;
  if (blob.height > 1) {
    cv::Mat pts(static_cast<int>(blob.height), static_cast<int>(blob.width), CV_32FC3);
    for (int r = 0; r < pts.rows; ++r)
      for (int c = 0; c < pts.cols; ++c) {
        const auto& p = xyz.at(c, r);
        const bool fin = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z > 0;
        pts.at<cv::Vec3f>(r, c) = fin ? cv::Vec3f(p.x, p.y, p.z) : cv::Vec3f(kNaN, kNaN, kNaN);
      }
    render::Camera cam = intrinsics ? intrinsics->camera : fit_camera(pts, where);
    if (cam.width != pts.cols || cam.height != pts.rows)
      throw InputError(where, "width, height",
                       fmt::format("the intrinsics' size {} x {} for an organised {} x {} cloud",
                                   cam.width, cam.height, pts.cols, pts.rows));
    v = empty_view(cam);
    v.points = pts;
    for (int r = 0; r < pts.rows; ++r)
      for (int c = 0; c < pts.cols; ++c)
        v.rgb.at<cv::Vec3b>(r, c) = colour(static_cast<std::size_t>(r) * pts.cols + c);
  } else {
    const render::Camera cam =
        intrinsics ? intrinsics->camera
                   : viewpoint_camera(xyz, where, scan ? 0.5 : 1.0, scan ? 0.5 : 0.0);
    if (!intrinsics)
      spdlog::info(
          "{}: unorganised, no --intrinsics: projected through a {} x {} pinhole at the "
          "cloud's origin (f = {:.0f} px)",
          where, cam.width, cam.height, cam.fx);
    v = empty_view(cam);
    // Each point into its pixel, the nearest kept (a z-buffer).
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      const auto& p = xyz[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !(p.z > 0)) continue;
      const auto uv = v.camera.project(Eigen::Vector3d(p.x, p.y, p.z));
      const int c = static_cast<int>(std::lround(uv.x())),
                r = static_cast<int>(std::lround(uv.y()));
      if (c < 0 || r < 0 || c >= v.camera.width || r >= v.camera.height) continue;
      auto& q = v.points.at<cv::Vec3f>(r, c);
      if (std::isfinite(q[2]) && q[2] <= p.z) continue;
      q = cv::Vec3f(p.x, p.y, p.z);
      v.rgb.at<cv::Vec3b>(r, c) = colour(i);
    }
  }
  if (v.valid_points() == 0) throw InputError(where, "points", "at least one finite point");
  v.T_input_camera = T_input_sensor;
  if (gl) v.T_input_camera.linear() *= Eigen::Vector3d(1, -1, -1).asDiagonal();
  return v;
}

View load_depth(const fs::path& depth, const fs::path& rgb, const Intrinsics& k) {
  const cv::Mat d = core::read_image(depth, cv::IMREAD_ANYDEPTH);
  if (d.channels() != 1 || (d.depth() != CV_16U && d.depth() != CV_32F))
    throw InputError(depth.string(), "type", "one channel, 16-bit integer or 32-bit float");
  const cv::Mat colour = core::read_image(rgb, cv::IMREAD_COLOR);
  const auto& cam = k.camera;
  for (const auto& [m, f] : {std::pair{d, depth}, std::pair{colour, rgb}})
    if (m.cols != cam.width || m.rows != cam.height)
      throw InputError(f.string(), "size",
                       fmt::format("{} x {} as in the intrinsics (it is {} x {})", cam.width,
                                   cam.height, m.cols, m.rows));
  cv::Mat metres;
  d.convertTo(metres, CV_64F, d.depth() == CV_16U ? k.depth_scale : 1.0);
  View v = view_of_depth(metres, colour, cam);
  if (v.valid_points() == 0) throw InputError(depth.string(), "depth", "at least one pixel > 0");
  return v;
}

View view_of_frame(const render::Frame& frame, const render::Camera& camera) {
  // The renderer puts pixel centres at c + 0.5; OpenCV and AprilTag at c.
  render::Camera cam = camera;
  cam.cx -= 0.5, cam.cy -= 0.5;
  cam.T_world_camera = geometry::Pose::Identity();
  cv::Mat metres;
  frame.depth.convertTo(metres, CV_64F);
  return view_of_depth(metres, frame.rgb.clone(), cam);
}

void save_depth_png(const View& view, const fs::path& png) {
  cv::Mat d(view.points.rows, view.points.cols, CV_16U, cv::Scalar(0));
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) {
      const float z = view.points.at<cv::Vec3f>(r, c)[2];
      if (std::isfinite(z))
        d.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(std::lround(z * 1000));
    }
  core::write_atomic_with(png, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), d)) throw core::IoError(png.string() + ": cannot write");
  });
}

}  // namespace tograsp::robot
