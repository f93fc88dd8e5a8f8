// The gripper and its MuJoCo trials.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/sim/stability.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

void bind_sim(py::module_& m) {
  m.def(
      "lift",
      [](const geometry::Mesh& mesh, const Eigen::Matrix4d& T, const GripperArg& gripper) {
        const auto pose = geometry::rigid_pose(T, "lift", "T_object_gripper");
        const auto g = load_gripper(gripper);
        sim::LiftResult r;
        {
          py::gil_scoped_release nogil;
          r = sim::LiftTrial(mesh, g).run(pose);
        }
        return py::dict(py::arg("stable") = r.stable, py::arg("outcome") = r.outcome,
                        py::arg("shift") = r.shift, py::arg("turn_deg") = r.turn_deg);
      },
      py::arg("mesh"), py::arg("T_object_gripper"), py::arg("gripper") = py::none(),
      "One MuJoCo lift-and-shake trial of the gripper at a 4x4 pose in the mesh's frame (metres): "
      "{'stable', 'outcome', 'shift' (m), 'turn_deg'}, as `stability label` records it. "
      "Deterministic. ValueError for a pose that is not rigid or an invalid mesh.");

  m.def(
      "label_stability",
      [](const geometry::Mesh& mesh, int count, const GripperArg& gripper, std::uint64_t seed,
         const std::string& name, int repeats, double jitter_mm) {
        if (count < 1) throw core::InputError("label_stability", "count", "at least 1");
        const auto g = load_gripper(gripper);
        sim::CandidateOptions candidates;
        candidates.repeats = repeats, candidates.jitter = jitter_mm * 1e-3;
        std::vector<nlohmann::json> records;
        {
          py::gil_scoped_release nogil;
          for (const auto& l : sim::label_object(mesh, g, count, seed, name, candidates))
            records.push_back(sim::to_json(l));
        }
        return json_list(records);
      },
      py::arg("mesh"), py::arg("count") = 100, py::arg("gripper") = py::none(), py::arg("seed") = 1,
      py::arg("name") = "", py::arg("repeats") = 0, py::arg("jitter_mm") = 0.5,
      "`count` candidates drawn as the robot side draws them, each lifted in MuJoCo and tested "
      "analytically: one dict per candidate, a line of `stability label`'s labels. With "
      "name='<category>/<id>' and the CLI's --seed, the labels equal the CLI's for that library "
      "object. repeats, jitter_mm: the CLI's --repeats, --jitter-mm (each label's held_share).");

  py::class_<grasp::Gripper>(m, "Gripper",
                             "A parallel-jaw gripper (configs/gripper*.yaml; metres, newtons).")
      .def(py::init([](const std::optional<fs::path>& file) {
             return load_gripper(file ? GripperArg(*file) : GripperArg());
           }),
           py::arg("path") = py::none(), "A gripper YAML; default the Franka Hand.")
      .def_readonly("name", &grasp::Gripper::name)
      .def_readonly("max_opening", &grasp::Gripper::max_opening)
      .def_readonly("finger_length", &grasp::Gripper::finger_length)
      .def_readonly("max_force", &grasp::Gripper::max_force)
      .def(
          "boxes",
          [](const grasp::Gripper& g, double opening) {
            std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
            for (const auto& b : g.boxes(opening)) out.emplace_back(b.centre, b.half);
            return out;
          },
          py::arg("opening"),
          "The palm's and the fingers' boxes in the gripper frame at an opening (m): a list of "
          "(centre, half extents); z is the approach, x the closing direction, the origin the "
          "TCP between the pads.")
      .def("__repr__", [](const grasp::Gripper& g) {
        return fmt::format("<tograsp.Gripper {} opening {:.0f} mm>", g.name, g.max_opening * 1e3);
      });
}

}  // namespace tograsp::python
