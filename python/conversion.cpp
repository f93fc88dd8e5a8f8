#include "conversion.hpp"

#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"

namespace tograsp::python {

MissingFile::MissingFile(const fs::path& p, const char* what)
    : std::runtime_error(fmt::format("{}: no such file or directory", p.string())),
      path(p.string()),
      reason(fmt::format("No such file or directory (expected {})", what)) {}

fs::path existing(const fs::path& path, const char* what) {
  if (!fs::exists(path)) throw MissingFile(path, what);
  return path;
}

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

[[noreturn]] void refuse(const std::string& name, const std::string& expected, const py::array& a) {
  throw core::InputError(fmt::format("{}: expected {}, got an array of dtype {} and shape {}", name,
                                     expected, py::str(a.dtype()).cast<std::string>(),
                                     shape_text(a)));
}

py::array as_array(const py::handle& h, const std::string& name) {
  if (!py::isinstance<py::array>(h))
    throw core::InputError(fmt::format("{}: expected a NumPy array, got {}", name,
                                       py::str(py::type::of(h)).cast<std::string>()));
  return py::reinterpret_borrow<py::array>(h);
}

std::pair<py::array_t<float>, cv::Mat> vectors3(const py::handle& h, const std::string& name) {
  const py::array a = as_array(h, name);
  if (a.dtype().kind() != 'f' || (a.ndim() != 2 && a.ndim() != 3) || a.shape(a.ndim() - 1) != 3 ||
      a.size() == 0)
    refuse(name, "a float array of shape (N, 3) or (H, W, 3)", a);
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  const int rows = a.ndim() == 3 ? static_cast<int>(a.shape(0)) : 1;
  const int cols = static_cast<int>(a.ndim() == 3 ? a.shape(1) : a.shape(0));
  return {f, cv::Mat(rows, cols, CV_32FC3, const_cast<float*>(f.data()))};
}

cv::Mat colours_bgr(const py::handle& h, const std::string& name, const cv::Size& size) {
  const py::array a = as_array(h, name);
  const bool shape_ok =
      a.ndim() >= 2 && a.shape(a.ndim() - 1) == 3 &&
      (a.ndim() == 3 ? cv::Size(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0))) == size
                     : a.ndim() == 2 && size.height == 1 && a.shape(0) == size.width);
  const char kind = a.dtype().kind();
  if (!shape_ok || !((kind == 'u' && a.itemsize() == 1) || kind == 'f'))
    refuse(name, "uint8 RGB, or floats in [0, 1], one colour per point (the points' shape)", a);
  cv::Mat rgb;
  if (kind == 'u') {
    auto u = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
    rgb = cv::Mat(size, CV_8UC3, const_cast<std::uint8_t*>(u.data())).clone();
  } else {
    auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    cv::Mat(size, CV_32FC3, const_cast<float*>(f.data())).convertTo(rgb, CV_8UC3, 255.0);
  }
  cv::cvtColor(rgb, rgb, cv::COLOR_RGB2BGR);
  return rgb;
}

cv::Mat image_bgr(const py::handle& h, const std::string& name) {
  const py::array a = as_array(h, name);
  if (a.ndim() != 3 || a.shape(2) != 3 || a.dtype().kind() != 'u' || a.itemsize() != 1 ||
      a.size() == 0)
    refuse(name, "a uint8 RGB image of shape (H, W, 3)", a);
  auto u = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC3,
                       const_cast<std::uint8_t*>(u.data())),
               bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat plane(const py::handle& h, const std::string& name, bool depth) {
  const py::array a = as_array(h, name);
  const char k = a.dtype().kind();
  const bool ok = a.ndim() == 2 && a.size() > 0 &&
                  (depth ? (k == 'u' && a.itemsize() == 2) || k == 'f'
                         : (k == 'u' && a.itemsize() == 1) || k == 'b');
  if (!ok)
    refuse(name,
           depth ? "a depth image of shape (H, W), uint16 (depth_scale units) or float (m)"
                 : "a mask of shape (H, W), uint8 or bool (non-zero: the object)",
           a);
  const cv::Size size(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  if (k == 'f') {
    auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    return cv::Mat(size, CV_32F, const_cast<float*>(f.data())).clone();
  }
  auto c = py::array::ensure(a, py::array::c_style);
  return cv::Mat(size, k == 'u' && depth ? CV_16U : CV_8U, const_cast<void*>(c.data())).clone();
}

std::optional<robot::Box> box6(const std::optional<std::vector<double>>& v, const char* name) {
  if (!v) return std::nullopt;
  if (v->size() != 6)
    throw core::InputError(fmt::format(
        "{}: expected 6 numbers (x0, y0, z0, x1, y1, z1, metres), got {}", name, v->size()));
  robot::Box b{Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]),
               Eigen::Vector3d((*v)[3], (*v)[4], (*v)[5])};
  if (!((b.max.array() > b.min.array()).all()))
    throw core::InputError(fmt::format("{}: expected each maximum above its minimum", name));
  return b;
}

grasp::Gripper load_gripper(const GripperArg& g) {
  if (!g) return grasp::Gripper::builtin();
  if (const auto* file = std::get_if<fs::path>(&*g))
    return grasp::Gripper::load(existing(*file, "a gripper YAML"));
  return std::get<grasp::Gripper>(*g);
}

py::list json_list(const std::vector<nlohmann::json>& records) {
  const py::object loads = py::module_::import("json").attr("loads");
  py::list out;
  for (const auto& r : records) out.append(loads(r.dump()));
  return out;
}

py::array_t<float> floats(const std::vector<float>& v) {
  return py::array_t<float>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::dict pose_dict(const geometry::Pose& T, const hand::Beta& beta) {
  py::dict d;
  d["T_camera_hand"] = Eigen::Matrix4d(T.matrix());
  d["joints"] = std::vector<double>(beta.begin(), beta.end());
  return d;
}

}  // namespace tograsp::python
