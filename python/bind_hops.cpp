// HOPS on one photo.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/nets/hops_predict.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

void bind_hops(ModelsClass& models) {
  models.def(
      "hops",
      [](Models& self, const py::object& image, const std::vector<int>& hand_box,
         const py::object& mask, const std::string& category, double fov,
         const std::optional<fs::path>& library) {
        if (hand_box.size() != 4)
          throw core::InputError("hand_box: expected 4 numbers x, y, w, h (pixels)");
        self.categories().get(category, "category");
        const cv::Mat bgr = image_bgr(image, "image"), m8 = plane(mask, "mask", false);
        nets::HopsPrediction p;
        {
          py::gil_scoped_release nogil;
          p = self.hops(library).predict_image(
              bgr, m8, cv::Rect(hand_box[0], hand_box[1], hand_box[2], hand_box[3]), fov, category);
        }
        py::dict d;
        d["hand"] = pose_dict(p.T_camera_hand_refined, p.beta_refined);
        d["hand_without_object"] = pose_dict(p.T_camera_hand, p.beta);
        d["T_camera_object"] = Eigen::Matrix4d(p.T_camera_object.matrix());
        d["category"] = p.category, d["mesh_id"] = p.mesh_id;
        d["probability"] = p.probability;
        return d;
      },
      py::arg("image"), py::arg("hand_box"), py::arg("mask"), py::arg("category"),
      py::arg("fov") = 50.0, py::arg("library") = py::none(),
      "HOPS on one photo (`tograsp hops predict`): `image` (H, W, 3) uint8 RGB, the hand's "
      "box (x, y, w, h pixels), the object's mask (H, W), the horizontal field of view in "
      "degrees. Returns the hand (4x4 pose in the camera frame, 21 joint angles in radians), "
      "the object's pose and the library mesh retrieved (`library`: default models/library).");
}

}  // namespace tograsp::python
