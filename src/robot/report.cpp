#include "tograsp/robot/report.hpp"

#include <fmt/format.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/geometry/shapes.hpp"
#include "tograsp/objects/sheet.hpp"
#include "tograsp/render/colour_map.hpp"
#include "tograsp/render/overlay.hpp"

namespace tograsp::robot {

namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

// The open gripper's wireframe (palm and fingers at `opening`) projected through `camera`.
void draw_gripper(cv::Mat& image, const render::Camera& camera, const geometry::Pose& T,
                  const grasp::Gripper& gripper, double opening, const cv::Scalar& colour,
                  int thickness) {
  for (const auto& b : gripper.boxes(opening)) {
    std::array<cv::Point, 8> px;
    bool seen = true;
    for (int k = 0; k < 8; ++k) {
      const Vector3d c = T * b.corner(k);
      const auto uv = camera.project(c);
      seen &= uv.allFinite();
      if (seen) px[k] = cv::Point(cvRound(uv.x()), cvRound(uv.y()));
    }
    if (!seen) continue;
    for (int a = 0; a < 8; ++a)
      for (const int bit : {1, 2, 4})
        if (!(a & bit)) cv::line(image, px[a], px[a | bit], colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat gripper_figure(const geometry::Mesh& mesh, const grasp::SurfaceGrasp& g,
                       const grasp::Gripper& gripper, int size) {
  const geometry::Pose T = grasp::gripper_pose(g);
  geometry::Mesh hand;
  for (const auto& b : gripper.boxes(gripper.max_opening))
    geometry::append(hand, geometry::box_mesh(b.centre, b.half), 0);
  hand.part_names = {"gripper"};
  render::Scene scene;
  scene.add_instance(scene.add_mesh(mesh, {objects::sheet_part_colours(mesh)}),
                     geometry::Pose::Identity(), 1);
  scene.add_instance(scene.add_mesh(hand, {{{0.45f, 0.45f, 0.5f}}}), T, 2);
  scene.commit();
  Eigen::AlignedBox3d box = geometry::bounds(mesh);
  for (const auto& b : gripper.boxes(gripper.max_opening)) {
    box.extend(T * (b.centre + b.half)), box.extend(T * (b.centre - b.half));
  }
  const Vector3d centre = box.center(), x = T.linear().col(0), y = T.linear().col(1),
                 z = T.linear().col(2);
  std::vector<cv::Mat> tiles;
  // From the gripper's side (its y axis), then from three-quarters above and behind it.
  for (const Vector3d& towards : {Vector3d(y), Vector3d((y - z + 0.6 * x).normalized())}) {
    render::Camera cam = render::Camera::with_fov(size, size, 40 * M_PI / 180);
    const double distance = box.sizes().norm() / (2 * std::tan(20 * M_PI / 180)) * 0.8;
    const Vector3d eye = centre + distance * towards, fwd = (centre - eye).normalized();
    Vector3d right = fwd.cross(-z);
    if (right.norm() < 1e-6) right = fwd.unitOrthogonal();
    right.normalize();
    cam.T_world_camera.linear() << right, fwd.cross(right), fwd;
    cam.T_world_camera.translation() = eye;
    render::RenderOptions opt;
    opt.lights = {{-fwd + 0.3 * right, 0.7f}};
    cv::Mat img = scene.render(cam, opt).rgb;
    const auto px = [&](const Vector3d& w) {
      const auto uv = cam.project(w);
      return cv::Point(cvRound(uv.x()), cvRound(uv.y()));
    };
    const double len = 0.04;
    const auto arrow = [&](const Vector3d& from, const Vector3d& dir, const cv::Scalar& c,
                           const std::string& label) {
      cv::arrowedLine(img, px(from), px(from + len * dir), c, 2, cv::LINE_AA, 0, 0.15);
      cv::putText(img, label, px(from + 1.15 * len * dir) + cv::Point(4, 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.55, c, 2, cv::LINE_AA);
    };
    const Vector3d tcp = T.translation();
    arrow(g.point, g.normal, {0, 0, 220}, "n");
    arrow(tcp, grasp::roll_reference(g.normal), {120, 120, 120}, "r");
    arrow(tcp, x, {0, 150, 0}, "x");
    arrow(tcp, z, {220, 80, 0}, "z = -n");
    cv::circle(img, px(g.point), 5, {0, 0, 220}, -1, cv::LINE_AA);
    cv::putText(img, "p", px(g.point) + cv::Point(-18, -6), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                {0, 0, 220}, 2, cv::LINE_AA);
    cv::drawMarker(img, px(tcp), {0, 0, 0}, cv::MARKER_CROSS, 14, 2, cv::LINE_AA);
    tiles.push_back(img);
  }
  cv::Mat out;
  cv::hconcat(tiles, out);
  cv::Mat caption(40, out.cols, CV_8UC3, cv::Scalar::all(255));
  cv::putText(caption,
              fmt::format("z = -n; x = r turned by w = {:.0f} deg about z; TCP = p + s n, s = "
                          "{:.0f} mm; left: along y",
                          g.roll * 180 / M_PI, 1000 * g.offset),
              {10, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::vconcat(out, caption, out);
  return out;
}

namespace {

// For each visible point, the nearest point candidates were drawn at (an index into
// object.points); one search serves every score.
std::vector<std::size_t> nearest_sampled(const Selection& s) {
  std::vector<char> drawn(s.object.points.size(), 0);
  for (const int i : s.candidate_point) drawn[static_cast<std::size_t>(i)] = 1;
  std::vector<std::size_t> sampled, nearest(drawn.size(), 0);
  for (std::size_t i = 0; i < drawn.size(); ++i)
    if (drawn[i]) sampled.push_back(i);
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    double d = 1e18;
    for (const std::size_t j : sampled) {
      const double e = (s.object.points[i] - s.object.points[j]).squaredNorm();
      if (e < d) d = e, nearest[i] = j;
    }
  }
  return nearest;
}

// Per visible point, the best score of the candidates at its nearest sampled point.
std::vector<float> point_values(const Selection& s, const std::vector<float>& score,
                                const std::vector<std::size_t>& nearest) {
  std::vector<float> best(s.object.points.size(), 0.f);
  for (std::size_t c = 0; c < score.size(); ++c) {
    float& b = best[static_cast<std::size_t>(s.candidate_point[c])];
    b = std::max(b, score[c]);
  }
  std::vector<float> out(nearest.size());
  for (std::size_t i = 0; i < nearest.size(); ++i) out[i] = best[nearest[i]];
  return out;
}

// Small views (a sparse unorganised cloud projected at one point per pixel) are drawn this many
// times larger, so that pictures are at least about 480 pixels high.
int enlargement(const View& view) {
  return std::max(1, 480 / std::max(1, view.camera.height));
}

cv::Mat enlarged(const cv::Mat& image, int up) {
  cv::Mat out;
  cv::resize(image, out, {}, up, up, cv::INTER_NEAREST);
  return out;
}

cv::Mat value_panel(const View& view, const Segmentation& seg, const std::vector<float>& v,
                    const std::function<Eigen::Vector3f(double)>& colour,
                    const std::string& title) {
  cv::Mat grey, out;
  cv::cvtColor(view.rgb, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  out = out * 0.6 + cv::Scalar::all(90);
  for (std::size_t i = 0; i < seg.pixels.size(); ++i) {
    const Eigen::Vector3f c = colour(v[i]) * 255.f;
    out.at<cv::Vec3b>(seg.pixels[i] / view.points.cols, seg.pixels[i] % view.points.cols) =
        cv::Vec3b(cv::saturate_cast<uchar>(c.z()), cv::saturate_cast<uchar>(c.y()),
                  cv::saturate_cast<uchar>(c.x()));
  }
  out = enlarged(out, enlargement(view));
  cv::putText(out, title, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 2, cv::LINE_AA);
  return out;
}

}  // namespace

std::string write_selection(const fs::path& dir, const View& view, const Segmentation& seg,
                            const Selection& s, const grasp::Gripper& gripper,
                            const GraspRun& run) {
  core::make_directories(dir);
  // grasps.png: the segmented object tinted, the tag's axes, the grasps (best drawn last); and
  // beside the view, the object and its grasps enlarged to the view's height.
  cv::Mat base = view.rgb.clone(), tint = view.rgb.clone();
  const int w = view.camera.width, up = enlargement(view);
  for (const int p : seg.pixels) tint.at<cv::Vec3b>(p / w, p % w) = {60, 200, 60};
  cv::addWeighted(base, 0.6, tint, 0.4, 0, base);
  base = enlarged(base, up);
  render::Camera cam = view.camera;  // of the enlarged image: pixel c's centre at up c + (up-1)/2
  cam.fx *= up, cam.fy *= up, cam.cx = cam.cx * up + (up - 1) / 2.0,
                              cam.cy = cam.cy * up + (up - 1) / 2.0;
  cam.width *= up, cam.height *= up;
  const auto annotate = [&](cv::Mat& img, const render::Camera& c) {
    if (run.tag) render::draw_axes(img, c, run.tag->T_camera_tag, 0.05);
    render::draw_axes(img, c, seg.T_camera_object, 0.03);
    for (std::size_t k = s.top.size(); k-- > 0;) {
      const auto& g = s.top[k];
      draw_gripper(img, c, g.T_camera_gripper, gripper, g.opening,
                   k == 0 ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 160, 255), k == 0 ? 2 : 1);
      const auto uv = c.project(g.T_camera_gripper.translation());
      if (uv.allFinite())
        cv::putText(img, std::to_string(k + 1), {cvRound(uv.x()) + 4, cvRound(uv.y()) - 4},
                    cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
    }
  };
  cv::Rect box;
  for (const int p : seg.pixels) box |= cv::Rect(p % w * up, p / w * up, up, up);
  const int side = std::max(box.width, box.height) * 5 / 4 + 40;
  cv::Rect crop(box.x + box.width / 2 - side / 2, box.y + box.height / 2 - side / 2, side, side);
  crop &= cv::Rect(0, 0, cam.width, cam.height);
  const double k = static_cast<double>(cam.height) / crop.height;
  cv::Mat zoom;
  cv::resize(base(crop), zoom, {cvRound(crop.width * k), cam.height}, 0, 0, cv::INTER_LINEAR);
  render::Camera zcam = cam;
  zcam.fx *= k, zcam.fy *= k, zcam.cx = (cam.cx - crop.x) * k, zcam.cy = (cam.cy - crop.y) * k;
  zcam.width = zoom.cols, zcam.height = zoom.rows;
  cv::Mat pic = base.clone();
  annotate(pic, cam);
  annotate(zoom, zcam);
  cv::putText(pic,
              fmt::format("{} / {}: {} valid of {} candidates{}", run.category, run.task,
                          s.counts.valid, s.counts.candidates, s.fallback ? " (fallback)" : ""),
              {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 2, cv::LINE_AA);
  cv::hconcat(pic, zoom, pic);
  core::write_png(dir / "grasps.png", pic);

  const auto nearest = nearest_sampled(s);
  const auto task = point_values(s, s.task, nearest),
             stable = point_values(s, s.stability, nearest);
  cv::Mat regions;
  cv::hconcat(
      value_panel(view, seg, task, render::suitable_colour,
                  fmt::format("TOG-T {}: suitable (green)", run.task)),
      value_panel(view, seg, stable, render::heat_colour, "TOG-S: stability (grey 0, red 1)"),
      regions);
  core::write_png(dir / "regions.png", regions);

  pcl::PointCloud<pcl::PointXYZRGB> ply;
  for (std::size_t i = 0; i < seg.points.size(); ++i) {
    const Eigen::Vector3f c = render::suitable_colour(task[i]) * 255.f;
    pcl::PointXYZRGB p(static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                       static_cast<std::uint8_t>(c.z()));
    p.x = static_cast<float>(seg.points[i].x()), p.y = static_cast<float>(seg.points[i].y());
    p.z = static_cast<float>(seg.points[i].z());
    ply.push_back(p);
  }
  core::write_atomic_with(dir / "object.ply", [&](const fs::path& tmp) {
    if (pcl::io::savePLYFileBinary(tmp.string(), ply) < 0)
      throw core::IoError((dir / "object.ply").string() + ": cannot write");
  });

  nlohmann::json j = {{"category", run.category},
                      {"task", run.task},
                      {"source", run.source},
                      {"object_found_by", run.found_by},
                      {"T_camera_object", geometry::pose_to_json(seg.T_camera_object)},
                      {"object_points", seg.points.size()}};
  Eigen::AlignedBox3d extent;
  for (const auto& p : s.object.points) extent.extend(p);
  j["visible_extent_object"] = {extent.sizes().x(), extent.sizes().y(), extent.sizes().z()};
  if (!run.clusters.empty()) {
    j["object_choice"] = run.choice;
    for (const auto& c : run.clusters)
      j["clusters"].push_back({{"rank", c.rank},
                               {"points", c.points},
                               {"length", c.length},
                               {"plausible_size", c.plausible_size},
                               {"touches_border", c.touches_border},
                               {"task_response", c.response},
                               {"valid", c.valid},
                               {"chosen", c.chosen}});
  }
  j["table"] = seg.has_table;  // false: no support plane, so no table constraint on grasps
  j["touches_border"] = seg.touches_border;
  j["fallback"] = s.fallback;  // true: no grasp passed both thresholds; TOG-S's was dropped
  if (seg.has_table)
    j["table_plane_camera"] = {seg.table[0], seg.table[1], seg.table[2], seg.table[3]};
  if (run.tag)
    j["tag"] = {{"id", run.tag->id},
                {"T_camera_tag", geometry::pose_to_json(run.tag->T_camera_tag)}};
  const auto& c = s.counts;
  for (const auto& [name, n] : c.named()) j["counts"][name] = n;
  for (const auto& [stage, sec] : s.seconds) j["seconds"][stage] = sec;
  j["grasps"] = nlohmann::json::array();
  std::string md = run.choice.empty() ? "" : fmt::format("The object: {}.\n\n", run.choice);
  md += fmt::format(
      "Grasps for `{}` on a {}: {} candidates; removed: {} unstable, {} not suitable, {} in "
      "collision, {} outside the approach cone, {} outside the workspace, {} without IK; {} "
      "valid.{}{}{}\n\n{}",
      run.task, run.category, c.candidates, c.unstable, c.unsuitable, c.collision, c.outside_cone,
      c.outside_workspace, c.no_ik, c.valid,
      s.fallback ? " None passed both thresholds: the grasps below are the fallback's, "
                   "task-suitable ones ranked with TOG-S's threshold ignored."
                 : "",
      seg.has_table ? ""
                    : " No support plane in the view: the object is its largest cluster, and "
                      "grasps are not kept clear of a table.",
      seg.touches_border ? " The object touches the image's border: part of it may be out of "
                           "view, and the grid is made from what is seen."
                         : "",
      s.top.empty() ? "No grasp passed every filter.\n"
                    : "| rank | task | stability | score | opening (mm) | TCP in camera (m) |\n"
                      "|---|---|---|---|---|---|\n");
  for (std::size_t k = 0; k < s.top.size(); ++k) {
    const auto& g = s.top[k];
    nlohmann::json e = {{"rank", k + 1},
                        {"task_score", g.task},
                        {"stability", g.stability},
                        {"score", g.score},
                        {"opening", g.opening},
                        {"g", grasp::to_json(g.g)},
                        {"T_camera_gripper", geometry::pose_to_json(g.T_camera_gripper)},
                        {"T_object_gripper", geometry::pose_to_json(g.T_object_gripper)},
                        {"T_base_gripper", geometry::pose_to_json(g.T_base_gripper)}};
    if (!view.T_input_camera.isApprox(geometry::Pose::Identity()))
      e["T_input_gripper"] = geometry::pose_to_json(view.T_input_camera * g.T_camera_gripper);
    if (run.tag)
      e["T_tag_gripper"] =
          geometry::pose_to_json(run.tag->T_camera_tag.inverse() * g.T_camera_gripper);
    if (!g.joints.empty()) e["joints"] = g.joints;
    j["grasps"].push_back(e);
    const Vector3d t = g.T_camera_gripper.translation();
    md += fmt::format("| {} | {:.2f} | {:.2f} | {:.2f} | {:.0f} | {:.3f} {:.3f} {:.3f} |\n", k + 1,
                      g.task, g.stability, g.score, 1000 * g.opening, t.x(), t.y(), t.z());
  }
  md += "\nSeconds:";
  for (const auto& [stage, sec] : s.seconds) md += fmt::format(" {} {:.3f};", stage, sec);
  md += "\n";
  core::write_file_atomic(dir / "grasps.json", j.dump(1) + "\n");
  return md;
}

}  // namespace tograsp::robot
