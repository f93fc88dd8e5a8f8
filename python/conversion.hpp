#pragma once
// Conversions between NumPy / Python values and the library's types, shared by the bindings
// (python/bind_*.cpp). Arrays are read in place when their dtype and layout allow; bad input
// throws core::InputError (ValueError in Python), a missing path MissingFile.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "tograsp/geometry/transform.hpp"
#include "tograsp/grasp/gripper.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/robot/segment.hpp"

namespace tograsp::python {

namespace py = pybind11;
namespace fs = std::filesystem;

// A path that does not exist: FileNotFoundError (an OSError) in Python. A C++ exception, so
// that it can be thrown without the GIL.
struct MissingFile : std::runtime_error {
  MissingFile(const fs::path& p, const char* what);
  std::string path, reason;
};

// `path`, or MissingFile naming `what` was expected there.
fs::path existing(const fs::path& path, const char* what);

// InputError "<name>: expected <expected>, got an array of dtype … and shape …".
[[noreturn]] void refuse(const std::string& name, const std::string& expected, const py::array& a);
// `h` as an array; InputError naming `name` for anything else.
py::array as_array(const py::handle& h, const std::string& name);
// An (N, 3) or (H, W, 3) real array as float32, read in place when it is float32 and
// C-contiguous. The returned array owns the memory the Mat views.
std::pair<py::array_t<float>, cv::Mat> vectors3(const py::handle& h, const std::string& name);
// Colours as 8-bit BGR: uint8 RGB as they are, or floats in [0, 1] (Open3D's), one per point.
cv::Mat colours_bgr(const py::handle& h, const std::string& name, const cv::Size& size);
// An (H, W, 3) uint8 RGB image as BGR.
cv::Mat image_bgr(const py::handle& h, const std::string& name);
// An (H, W) single-channel array: uint16 or float32 depth, or a uint8 / bool mask.
cv::Mat plane(const py::handle& h, const std::string& name, bool depth);
// Six numbers x0, y0, z0, x1, y1, z1 (metres) as a box, each maximum above its minimum.
std::optional<robot::Box> box6(const std::optional<std::vector<double>>& v, const char* name);

// A gripper argument: a Gripper, a gripper YAML's path, or None (the Franka Hand).
using GripperArg = std::optional<std::variant<grasp::Gripper, fs::path>>;
grasp::Gripper load_gripper(const GripperArg& g);

// JSON records (as the CLI writes them) as a list of Python dicts.
py::list json_list(const std::vector<nlohmann::json>& records);
py::array_t<float> floats(const std::vector<float>& v);
// {"T_camera_hand": 4x4, "joints": 21 radians}.
py::dict pose_dict(const geometry::Pose& T, const hand::Beta& beta);

// (name, value) pairs as a dict in their order.
template <class Pairs>
py::dict ordered(const Pairs& pairs) {
  py::dict d;
  for (const auto& [k, v] : pairs) d[py::str(k)] = v;
  return d;
}

}  // namespace tograsp::python
