// The robot side: intrinsics, ranked grasps, and the Models that make them.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <chrono>
#include <opencv2/core.hpp>

#include "tograsp/robot/pipeline.hpp"
#include "tograsp/robot/view.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

ModelsClass bind_robot(py::module_& m) {
  py::class_<robot::Intrinsics>(m, "Intrinsics", "A pinhole camera (pixels; OpenCV's convention).")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height,
                       double depth_scale) {
             if (!(fx > 0 && fy > 0) || width < 1 || height < 1 || width > 16384 ||
                 height > 16384 || !(depth_scale > 0) || !std::isfinite(cx) || !std::isfinite(cy))
               throw core::InputError(
                   "Intrinsics: expected positive fx, fy and depth_scale, width and height from 1 "
                   "to 16384 pixels (as intrinsics files), finite cx, cy");
             robot::Intrinsics k;
             k.camera.fx = fx, k.camera.fy = fy, k.camera.cx = cx, k.camera.cy = cy;
             k.camera.width = width, k.camera.height = height, k.depth_scale = depth_scale;
             return k;
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width"),
           py::arg("height"), py::arg("depth_scale") = 1e-3)
      .def_static(
          "load",
          [](const fs::path& yaml) {
            return robot::load_intrinsics(existing(yaml, "a YAML file"));
          },
          py::arg("path"), "The YAML `tograsp grasp --intrinsics` reads.")
      .def_property_readonly("fx", [](const robot::Intrinsics& k) { return k.camera.fx; })
      .def_property_readonly("fy", [](const robot::Intrinsics& k) { return k.camera.fy; })
      .def_property_readonly("cx", [](const robot::Intrinsics& k) { return k.camera.cx; })
      .def_property_readonly("cy", [](const robot::Intrinsics& k) { return k.camera.cy; })
      .def_property_readonly("width", [](const robot::Intrinsics& k) { return k.camera.width; })
      .def_property_readonly("height", [](const robot::Intrinsics& k) { return k.camera.height; })
      .def_readonly("depth_scale", &robot::Intrinsics::depth_scale);

  py::class_<Grasp>(m, "Grasp", "One ranked gripper grasp.")
      .def_readonly("pose", &Grasp::pose, "4x4 gripper pose in the input's frame (m)")
      .def_readonly("T_camera_gripper", &Grasp::T_camera_gripper)
      .def_readonly("T_object_gripper", &Grasp::T_object_gripper)
      .def_readonly("T_base_gripper", &Grasp::T_base_gripper)
      .def_readonly("opening", &Grasp::opening, "width the fingers close to, m")
      .def_readonly("task", &Grasp::task, "TOG-T's task suitability in [0, 1]")
      .def_readonly("stability", &Grasp::stability, "TOG-S's stability in [0, 1]")
      .def_readonly("score", &Grasp::score, "the rank's score: task x stability")
      .def_readonly("point", &Grasp::point, "g's surface point, object frame")
      .def_readonly("normal", &Grasp::normal, "g's approach normal n, object frame")
      .def_readonly("roll", &Grasp::roll, "g's roll omega, radians")
      .def_readonly("offset", &Grasp::offset, "g's offset s along n, m")
      .def_readonly("joints", &Grasp::joints, "the arm's IK solution (with a robot URDF)")
      .def("__repr__", [](const Grasp& g) {
        return fmt::format("<tograsp.Grasp task {:.2f} stability {:.2f} opening {:.1f} mm>", g.task,
                           g.stability, g.opening * 1e3);
      });

  py::class_<GraspResult>(m, "GraspResult",
                          "The ranked grasps of one view (a sequence, best first) and how "
                          "they were found.")
      .def("__len__", [](const GraspResult& r) { return r.grasps.size(); })
      .def(
          "__getitem__",
          [](const GraspResult& r, py::ssize_t i) {
            const auto n = static_cast<py::ssize_t>(r.grasps.size());
            if (i < 0) i += n;
            if (i < 0 || i >= n) throw py::index_error("grasp index out of range");
            return r.grasps[static_cast<std::size_t>(i)];
          },
          py::arg("index"))
      .def(
          "__iter__",
          [](const GraspResult& r) { return py::make_iterator(r.grasps.begin(), r.grasps.end()); },
          py::keep_alive<0, 1>())
      .def_readonly("category", &GraspResult::category)
      .def_readonly("task", &GraspResult::task)
      .def_readonly("found_by", &GraspResult::found_by,
                    "how the object was found: 'tag', 'roi', 'cluster', or 'cluster (no tag "
                    "visible)' when no tag was seen")
      .def_readonly("choice", &GraspResult::choice,
                    "found among clusters: which one and why (TOG-T's response for the task); "
                    "empty otherwise")
      .def_readonly("grasps", &GraspResult::grasps)
      .def_readonly("fallback", &GraspResult::fallback,
                    "the grasps are the fallback's: none passed both thresholds")
      .def_property_readonly(
          "seconds", [](const GraspResult& r) { return ordered(r.seconds); },
          "seconds per stage of the C++ work, in order (view: the arrays into a view)")
      .def_property_readonly(
          "counts", [](const GraspResult& r) { return ordered(r.counts); },
          "candidates removed by each filter, in order, and the valid ones")
      .def_readonly("T_input_camera", &GraspResult::T_input_camera)
      .def_readonly("T_camera_object", &GraspResult::T_camera_object)
      .def_readonly("object_points", &GraspResult::object_points)
      .def_readonly("tag_id", &GraspResult::tag_id)
      .def("__repr__", [](const GraspResult& r) {
        return fmt::format("<tograsp.GraspResult {} / {}: {} grasps of {} candidates>", r.category,
                           r.task, r.grasps.size(), r.counts[0].second);
      });

  ModelsClass models(m, "Models",
                     "The trained models: TOG-T, TOG-S (per gripper), HOPS, the segmentation, "
                     "the object library and MediaPipe Hands. Each loads on first use and is "
                     "kept; calls from several threads are safe.");
  models
      .def(py::init<const std::optional<fs::path>&>(), py::arg("path") = py::none(),
           "A models folder; default $TOGRASP_MODELS, else the shipped models/ "
           "(models/MODELS.md). FileNotFoundError when it does not exist.")
      .def_property_readonly("path", &Models::path)
      .def(
          "grasp",
          [](Models& self, const py::object& points, const py::object& normals,
             const py::object& colors, const py::object& depth, const py::object& rgb,
             const std::string& task, const std::optional<std::string>& category,
             const std::optional<robot::Intrinsics>& intrinsics,
             const std::optional<std::vector<double>>& roi, bool cluster,
             const std::optional<std::string>& tag, double tag_size,
             const std::optional<std::vector<double>>& tag_box, const GripperArg& gripper,
             const std::optional<fs::path>& robot_file,
             const std::optional<Eigen::Matrix4d>& viewpoint, int top, int surface_points,
             int rolls, double min_task, double min_stability,
             const std::optional<double>& stability_weight, bool fallback, bool gated,
             std::uint64_t seed) {
            robot::GraspRequest rq;
            rq.task = task, rq.category = category.value_or("");
            rq.roi = box6(roi, "roi"), rq.tag_box = box6(tag_box, "tag_box");
            rq.cluster = cluster;
            rq.names = {"task", "roi=", "cluster=True"};
            if (tag) rq.tag_family = *tag;
            if (!(tag_size > 0)) throw core::InputError("tag_size: expected a positive size, m");
            auto& c = rq.candidates;
            if (top < 1 || surface_points < 1 || rolls < 1 || rolls > 64)
              throw core::InputError(
                  "top, surface_points, rolls: expected at least 1 (rolls at most 64)");
            if (!(min_task >= 0 && min_task <= 1 && min_stability >= 0 && min_stability <= 1))
              throw core::InputError("min_task, min_stability: expected values in [0, 1]");
            rq.tag_size = tag_size;
            c.top_k = top, c.points = surface_points, c.rolls = rolls;
            c.min_task = min_task, c.min_stability = min_stability;
            c.fallback = fallback, c.gate = gated, c.seed = seed;
            if (stability_weight && !(*stability_weight >= 1))
              throw core::InputError("stability_weight: expected 1 or more (or None)");
            c.stability_weight = stability_weight.value_or(0);
            const robot::Intrinsics* k = intrinsics ? &*intrinsics : nullptr;
            if (points.is_none() == depth.is_none())
              throw core::InputError("grasp: expected points (a cloud) or depth with rgb");
            robot::View view;
            const auto t0 = std::chrono::steady_clock::now();
            if (!depth.is_none()) {
              if (!k || rgb.is_none() || !normals.is_none() || !colors.is_none())
                throw core::InputError(
                    "grasp: expected depth with rgb and intrinsics (no normals or colors)");
              const cv::Mat d = plane(depth, "depth", true), bgr = image_bgr(rgb, "rgb");
              py::gil_scoped_release nogil;
              view = robot::view_of_depth(d, bgr, *k, "depth", "rgb");
            } else {
              robot::Cloud cloud;
              const auto [keep, pts] = vectors3(points, "points");
              cloud.points = pts;
              std::optional<std::pair<py::array_t<float>, cv::Mat>> n;
              if (!normals.is_none()) {
                n = vectors3(normals, "normals");
                if (n->second.size() != pts.size())
                  refuse("normals", "one normal per point (the points' shape)",
                         as_array(normals, ""));
                cloud.normals = n->second;
              }
              if (!colors.is_none()) cloud.colours = colours_bgr(colors, "colors", pts.size());
              if (viewpoint) cloud.T_input_sensor.matrix() = *viewpoint;
              py::gil_scoped_release nogil;
              view = robot::view_of_cloud(cloud, k, "cloud");
            }
            const double view_seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            py::gil_scoped_release nogil;
            GraspResult r = self.grasp(
                view, rq, load_gripper(gripper),
                robot_file ? robot::RobotConfig::load(existing(*robot_file, "a robot YAML"))
                           : robot::RobotConfig{},
                depth.is_none() ? "cloud" : "depth image");
            r.seconds.insert(r.seconds.begin(), {"view", view_seconds});
            return r;
          },
          py::arg("points") = py::none(), py::arg("normals") = py::none(),
          py::arg("colors") = py::none(), py::kw_only(), py::arg("depth") = py::none(),
          py::arg("rgb") = py::none(), py::arg("task"), py::arg("category") = py::none(),
          py::arg("intrinsics") = py::none(), py::arg("roi") = py::none(),
          py::arg("cluster") = false, py::arg("tag") = py::none(), py::arg("tag_size") = 0.06,
          py::arg("tag_box") = py::none(), py::arg("gripper") = py::none(),
          py::arg("robot") = py::none(), py::arg("viewpoint") = py::none(), py::arg("top") = 5,
          py::arg("surface_points") = 300, py::arg("rolls") = grasp::kCandidateRolls,
          py::arg("min_task") = 0.5, py::arg("min_stability") = 0.5,
          py::arg("stability_weight") = py::none(), py::arg("fallback") = false,
          py::arg("gated") = false, py::arg("seed") = 1,
          R"(Task-oriented gripper grasps on one RGB-D view (`tograsp grasp`, docs/robot.md).

The view: `points` (N, 3) or organised (H, W, 3) floats in metres (NaN: no point), with
optional `normals` and `colors` (uint8 RGB or floats in [0, 1]) of the same shape and the
sensor's pose `viewpoint` (4x4) in the points' frame; or `depth` (H, W; uint16 in
intrinsics.depth_scale units, or float metres) with `rgb` (H, W, 3 uint8) and `intrinsics`.
The object: `roi` (x0, y0, z0, x1, y1, z1 in the camera frame), or `cluster=True` (the largest
cluster above the table), else an AprilTag of family `tag` (default tag36h11) and `tag_size`.
`gripper`: a gripper YAML (default the Franka Hand); `robot`: a robot YAML (base, workspace,
approach cone, URDF). The valid grasps are ranked by task x stability, TOG-S's odds divided by
`stability_weight` (default None: the weight its training gave positives; 1: the plain
product). Returns a GraspResult: up to `top` grasps, best first, with 4x4 poses in the input's
frame. ValueError for bad input, FileNotFoundError for missing files.)")
      .def(
          "regions",
          [](Models& self, const geometry::Mesh& mesh, const std::string& category,
             const std::string& task, const GripperArg& gripper, int rolls, bool force) {
            if (rolls < 1 || rolls > 64) throw core::InputError("rolls: expected 1 to 64");
            std::pair<std::vector<float>, std::vector<float>> s;
            {
              py::gil_scoped_release nogil;
              s = self.regions(mesh, category, task, load_gripper(gripper), rolls, force);
            }
            py::dict d;
            d["suitability"] = floats(s.first);
            d["stability"] = floats(s.second);
            return d;
          },
          py::arg("mesh"), py::arg("category"), py::arg("task"), py::arg("gripper") = py::none(),
          py::arg("rolls") = 8, py::arg("force") = false,
          "Per face of a mesh in its category's canonical frame (`tograsp regions`): "
          "{'suitability': TOG-T for the task, 'stability': TOG-S}, (M,) float32 each. "
          "ValueError for a mesh that does not look like the category (unless force).");
  return models;
}

}  // namespace tograsp::python
