// The submodule tograsp.hands: real-image hands (MediaPipe Hands).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/hands/detect.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

namespace {

auto points21(std::array<Eigen::Vector3d, 21> hands::Hand::*points) {
  return [points](const hands::Hand& h) {
    Eigen::Matrix<double, 21, 3, Eigen::RowMajor> a;
    for (int i = 0; i < 21; ++i) a.row(i) = (h.*points)[i];
    return a;
  };
}

}  // namespace

void bind_hands(py::module_& m) {
  auto hands_m = m.def_submodule("hands", "Real-image hand detection (MediaPipe Hands).");
  py::class_<hands::Hand>(hands_m, "Hand", "A hand found in an image.")
      .def_property_readonly("landmarks", points21(&hands::Hand::landmarks),
                             "(21, 3): x, y in pixels, z relative depth (MediaPipe's order)")
      .def_property_readonly("world", points21(&hands::Hand::world),
                             "(21, 3) metres about the hand's centre")
      .def_readonly("right", &hands::Hand::right, "the person's right hand")
      .def_readonly("handedness", &hands::Hand::handedness)
      .def_readonly("presence", &hands::Hand::presence)
      .def_property_readonly("palm_score", [](const hands::Hand& h) { return h.palm.score; })
      .def("__repr__", [](const hands::Hand& h) {
        return fmt::format("<tograsp.hands.Hand {} presence {:.2f}>", h.right ? "right" : "left",
                           h.presence);
      });
  hands_m.def(
      "detect",
      [](const py::object& image, Models* models, bool full, int max_hands) {
        if (max_hands < 1 || max_hands > 16) throw core::InputError("max_hands: expected 1 to 16");
        const cv::Mat bgr = image_bgr(image, "image");
        py::gil_scoped_release nogil;
        return (models ? *models : default_models_instance()).detector(full, max_hands).detect(bgr);
      },
      py::arg("image"), py::arg("models") = nullptr, py::arg("full") = true,
      py::arg("max_hands") = 2,
      "Hands in an (H, W, 3) uint8 RGB image, highest palm score first (`tograsp hands "
      "detect`): MediaPipe Hands' full or lite models from `models` (a Models; default the "
      "shipped ones).");
}

}  // namespace tograsp::python
