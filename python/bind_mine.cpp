// Mining images held in memory.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/dataset/mined.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

void bind_mine(ModelsClass& models) {
  models.def(
      "mine",
      [](Models& self, const py::list& images, const std::vector<std::string>& tasks,
         const std::string& hand, double fov, double min_probability, double max_offset,
         const std::optional<fs::path>& library) {
        if (!(fov >= 5 && fov <= 150)) throw core::InputError("fov: expected 5 to 150 degrees");
        std::vector<cv::Mat> bgr;
        for (std::size_t i = 0; i < images.size(); ++i)
          bgr.push_back(image_bgr(images[i], fmt::format("images[{}]", i)));
        std::vector<nlohmann::json> records;
        {
          py::gil_scoped_release nogil;
          for (const auto& r :
               self.miner(hand, fov, min_probability, max_offset, library).mine(bgr, tasks))
            records.push_back(dataset::to_json(r));
        }
        return json_list(records);
      },
      py::arg("images"), py::arg("tasks"), py::arg("hand") = "hops", py::arg("fov") = 50.0,
      py::arg("min_probability") = 0.05, py::arg("max_offset") = 0.05,
      py::arg("library") = py::none(),
      "Task-oriented human grasps mined from images in memory (`tograsp mine`, "
      "docs/mining.md): `images` a list of (H, W, 3) uint8 RGB arrays, `tasks` one per image; "
      "`hand` 'hops' (the segmentation and HOPS) or 'mediapipe' (real photos). One dict per "
      "image, as `mine` records them: 'status' 'mined' with 'grasp' (g = point, normal, "
      "roll, offset in the retrieved mesh's frame), 'category', 'mesh_id', 'part', poses; "
      "or 'rejected' with 'rejection' and 'reason'.");
}

}  // namespace tograsp::python
