// The Python module `tograsp` (docs/python.md): the robot side, meshes, voxel grids, regions,
// HOPS and the real-image hand detector on NumPy arrays. Arrays are read in place when their
// dtype and layout allow; the GIL is released while C++ works; InputError becomes ValueError,
// IoError and missing files OSError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <variant>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/image.hpp"
#include "tograsp/core/log.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/voxel.hpp"
#include "tograsp/hands/detect.hpp"
#include "tograsp/mine/mining.hpp"
#include "tograsp/nets/hops_predict.hpp"
#include "tograsp/nets/runtime.hpp"
#include "tograsp/nets/tog.hpp"
#include "tograsp/nets/tog_data.hpp"
#include "tograsp/objects/import.hpp"
#include "tograsp/objects/library.hpp"
#include "tograsp/objects/procedural_library.hpp"
#include "tograsp/robot/pipeline.hpp"
#include "tograsp/sim/stability.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace tograsp;

namespace {

// A path that does not exist: FileNotFoundError (an OSError) in Python. A C++ exception, so
// that it can be thrown without the GIL.
struct MissingFile : std::runtime_error {
  MissingFile(const fs::path& p, const char* what)
      : std::runtime_error(fmt::format("{}: no such file or directory", p.string())),
        path(p.string()),
        reason(fmt::format("No such file or directory (expected {})", what)) {}
  std::string path, reason;
};

fs::path existing(const fs::path& path, const char* what) {
  if (!fs::exists(path)) throw MissingFile(path, what);
  return path;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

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

// An (N, 3) or (H, W, 3) real array as float32, read in place when it is float32 and
// C-contiguous. The returned array owns the memory the Mat views.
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

// Colours as 8-bit BGR: uint8 RGB as they are, or floats in [0, 1] (Open3D's), one per point.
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

// An (H, W, 3) uint8 RGB image as BGR.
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

// An (H, W) single-channel array: uint16 or float32 depth, or a uint8 / bool mask.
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

// A gripper argument: a Gripper, a gripper YAML's path, or None (the Franka Hand).
using GripperArg = std::optional<std::variant<grasp::Gripper, fs::path>>;
grasp::Gripper load_gripper(const GripperArg& g) {
  if (!g) return grasp::Gripper::builtin();
  if (const auto* file = std::get_if<fs::path>(&*g))
    return grasp::Gripper::load(existing(*file, "a gripper YAML"));
  return std::get<grasp::Gripper>(*g);
}

// JSON records (as the CLI writes them) as a list of Python dicts.
py::list json_list(const std::vector<nlohmann::json>& records) {
  const py::object loads = py::module_::import("json").attr("loads");
  py::list out;
  for (const auto& r : records) out.append(loads(r.dump()));
  return out;
}

py::array_t<float> floats(const std::vector<float>& v) {
  return py::array_t<float>(static_cast<py::ssize_t>(v.size()), v.data());
}

fs::path default_models() {
  const char* env = std::getenv("TOGRASP_MODELS");
  return env && *env ? fs::path(env) : fs::path(TOGRASP_MODELS_DIR);
}

struct Grasp {
  Eigen::Matrix4d pose, T_camera_gripper, T_object_gripper, T_base_gripper;
  double opening = 0;
  float task = 0, stability = 0, score = 0;
  Eigen::Vector3d point, normal;
  double roll = 0, offset = 0;
  std::vector<double> joints;
};

struct GraspResult {
  std::string category, task, found_by;
  std::vector<Grasp> grasps;
  bool fallback = false;
  std::vector<std::pair<std::string, double>> seconds;
  std::vector<std::pair<std::string, int>> counts;
  Eigen::Matrix4d T_input_camera, T_camera_object;
  int object_points = 0;
  std::optional<int> tag_id;
};

template <class Pairs>
py::dict ordered(const Pairs& pairs) {
  py::dict d;
  for (const auto& [k, v] : pairs) d[py::str(k)] = v;
  return d;
}

class Models {
 public:
  explicit Models(const std::optional<fs::path>& path)
      : dir_(existing(path ? *path : default_models(), "a models folder")) {
    if (!fs::is_directory(dir_))
      throw core::InputError(dir_.string(), "", "a models folder (togt/, togs/, hops/, ...)");
  }
  const fs::path& path() const { return dir_; }

  GraspResult grasp(const robot::View& view, const robot::GraspRequest& rq,
                    const grasp::Gripper& gripper, const robot::RobotConfig& robot,
                    const std::string& where) {
    std::unique_ptr<robot::ArmIk> ik;
    if (!robot.urdf.empty())
      ik = std::make_unique<robot::ArmIk>(robot.urdf, robot.base_link, robot.tip_link);
    auto scorer_for = [&](const std::string& category) {
      return scorers_.scorer(dir_, category, rq.task, gripper);
    };
    const auto out =
        robot::grasp_in_view(view, rq, categories_, gripper, robot, ik.get(), scorer_for, where);
    GraspResult r;
    r.category = out.category, r.task = rq.task, r.found_by = out.found_by;
    r.fallback = out.selection.fallback;
    r.seconds = out.selection.seconds;
    r.counts = out.selection.counts.named();
    r.T_input_camera = view.T_input_camera.matrix();
    r.T_camera_object = out.segmentation.T_camera_object.matrix();
    r.object_points = static_cast<int>(out.segmentation.points.size());
    if (out.tag) r.tag_id = out.tag->id;
    for (const auto& g : out.selection.top)
      r.grasps.push_back({(view.T_input_camera * g.T_camera_gripper).matrix(),
                          g.T_camera_gripper.matrix(), g.T_object_gripper.matrix(),
                          g.T_base_gripper.matrix(), g.opening, g.task, g.stability, g.score,
                          g.g.point, g.g.normal, g.g.roll, g.g.offset, g.joints});
    return r;
  }

  // Per face: TOG-T's suitability for the task, TOG-S's stability (the best over rolls).
  std::pair<std::vector<float>, std::vector<float>> regions(const geometry::Mesh& mesh,
                                                            const std::string& category,
                                                            const std::string& task,
                                                            const grasp::Gripper& g, int rolls,
                                                            bool force) {
    const auto& c = categories_.get(category, "category");
    categories_.category_of_task(task, category, "task");
    if (!force) objects::require_category_fit(mesh, c, "mesh");
    const auto grid = geometry::voxelize_solid(mesh, geometry::fit_frame(geometry::bounds(mesh)));
    const robot::TogModels m = scorers_.models(dir_, g);
    return {nets::face_scores(*m.togt, mesh, grid, m.togt->task_index(category, task), rolls),
            nets::face_scores(*m.togs, mesh, grid, -1, rolls)};
  }

  const nets::HopsPredictor& hops(const std::optional<fs::path>& library) {
    std::lock_guard<std::mutex> lock(mutex_);
    const fs::path lib = library ? existing(*library, "an object library")
                                 : objects::release_library(dir_, categories_);
    if (!hops_ || hops_library_ != lib) {
      hops_ = std::make_unique<nets::HopsPredictor>(existing(dir_ / "hops", "HOPS"), lib);
      hops_library_ = lib;
    }
    return *hops_;
  }

  // A miner per set of options, the models loaded once each.
  mine::ImageMiner& miner(const std::string& hand, double fov, double min_probability,
                          double max_offset, const std::optional<fs::path>& library) {
    std::lock_guard<std::mutex> lock(mutex_);
    const fs::path lib = library ? existing(*library, "an object library")
                                 : objects::release_library(dir_, categories_);
    const std::string key =
        fmt::format("{}\n{}\n{}\n{}\n{}", hand, fov, min_probability, max_offset, lib.string());
    auto& m = miners_[key];
    if (!m) {
      mine::MineOptions o;
      mine::use_models(o, dir_, hand);
      o.library = lib, o.fov_deg = fov;
      o.min_probability = min_probability, o.max_offset = max_offset;
      existing(o.hops_model, "HOPS");
      m = std::make_unique<mine::ImageMiner>(o, categories_);
    }
    return *m;
  }

  const hands::Detector& detector(bool full, int max_hands) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& d = detectors_[{full, max_hands}];
    if (!d) {
      hands::DetectorOptions o;
      o.full = full, o.max_hands = max_hands;
      d = std::make_unique<hands::Detector>(existing(dir_ / "mediapipe", "MediaPipe Hands"), o);
    }
    return *d;
  }

  const objects::CategoryRegistry& categories() const { return categories_; }

 private:
  fs::path dir_;
  objects::CategoryRegistry categories_ = objects::CategoryRegistry::builtin();
  std::mutex mutex_;
  robot::ScorerCache scorers_;
  std::unique_ptr<nets::HopsPredictor> hops_;
  fs::path hops_library_;
  std::map<std::pair<bool, int>, std::unique_ptr<hands::Detector>> detectors_;
  std::map<std::string, std::unique_ptr<mine::ImageMiner>> miners_;
};

// The models `tograsp.hands.detect` uses without a Models: the shipped ones, loaded once.
Models& default_models_instance() {
  static Models m(std::nullopt);
  return m;
}

py::dict pose_dict(const geometry::Pose& T, const hand::Beta& beta) {
  py::dict d;
  d["T_camera_hand"] = Eigen::Matrix4d(T.matrix());
  d["joints"] = std::vector<double>(beta.begin(), beta.end());
  return d;
}

// A mesh's vector of fixed-size rows (vertices, faces) as an (N, 3) NumPy array, no copy: the
// array keeps the mesh alive.
template <class T, class Rows>
auto rows_property(Rows geometry::Mesh::*rows) {
  return [rows](const py::object& self) {
    auto& v = self.cast<geometry::Mesh&>().*rows;
    return py::array_t<T>(
        {static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
        {static_cast<py::ssize_t>(sizeof(v[0])), static_cast<py::ssize_t>(sizeof(T))},
        reinterpret_cast<T*>(v.data()), self);
  };
}

// A hand's 21 points (landmarks, world) as a (21, 3) array.
auto points21(std::array<Eigen::Vector3d, 21> hands::Hand::*points) {
  return [points](const hands::Hand& h) {
    Eigen::Matrix<double, 21, 3, Eigen::RowMajor> a;
    for (int i = 0; i < 21; ++i) a.row(i) = (h.*points)[i];
    return a;
  };
}

}  // namespace

PYBIND11_MODULE(tograsp, m) {
  m.doc() =
      "tograsp: task-oriented grasping learned from human activity images (Kokic, Kragic, Bohg, "
      "RA-L 2020). NumPy in, NumPy out; docs/python.md.";
  m.attr("__version__") = TOGRASP_VERSION;
  core::init_logging("warn");
  // The CLI's defaults: every core for our workers and LibTorch's (which starts with one).
  core::set_default_threads(0);
  nets::set_threads(0);
  if (nets::slow_blas_in_use())
    PyErr_WarnEx(PyExc_RuntimeWarning,
                 ("LibTorch calls a slow BLAS (" + nets::blas_library() +
                  "): install libopenblas0-openmp (scripts/install-deps.sh)")
                     .c_str(),
                 1);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const core::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const core::IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const MissingFile& e) {
      PyErr_SetObject(PyExc_FileNotFoundError, py::make_tuple(ENOENT, e.reason, e.path).ptr());
    }
  });

  m.def(
      "set_threads",
      [](int threads) {
        if (threads < 0) throw core::InputError("threads: expected 0 (every core) or more");
        core::set_default_threads(threads);
        return nets::set_threads(threads);
      },
      py::arg("threads"),
      "Worker threads, LibTorch's included (0: every core, the default); returns the count.");
  m.def(
      "set_log_level", [](const std::string& level) { core::init_logging(level); },
      py::arg("level"),
      "The C++ log level: trace, debug, info, warn (the default here), error or off.");

  py::class_<geometry::Mesh>(m, "Mesh",
                             "A triangle mesh in metres, faces counter-clockwise seen from "
                             "outside, with optional per-face part labels.")
      .def(py::init([](const py::array_t<double, py::array::c_style | py::array::forcecast>& v,
                       const py::array_t<int, py::array::c_style | py::array::forcecast>& f,
                       const std::optional<std::vector<int>>& face_parts,
                       const std::vector<std::string>& part_names) {
             if (v.ndim() != 2 || v.shape(1) != 3)
               refuse("vertices", "an array of shape (N, 3)", v);
             if (f.ndim() != 2 || f.shape(1) != 3) refuse("faces", "an array of shape (M, 3)", f);
             geometry::Mesh mesh;
             for (py::ssize_t i = 0; i < v.shape(0); ++i)
               mesh.vertices.emplace_back(v.at(i, 0), v.at(i, 1), v.at(i, 2));
             for (py::ssize_t i = 0; i < f.shape(0); ++i)
               mesh.faces.emplace_back(f.at(i, 0), f.at(i, 1), f.at(i, 2));
             if (face_parts) mesh.face_parts = *face_parts, mesh.part_names = part_names;
             geometry::validate(mesh, "Mesh");
             return mesh;
           }),
           py::arg("vertices"), py::arg("faces"), py::arg("face_parts") = py::none(),
           py::arg("part_names") = std::vector<std::string>{},
           "From vertices (N, 3) in metres and faces (M, 3) of vertex indices, optionally a part "
           "index per face into part_names (a library object's parts.json); ValueError for "
           "non-finite vertices, indices out of range, zero-area faces or part labels that are "
           "not one valid index per face.")
      .def_property_readonly("vertices", rows_property<double>(&geometry::Mesh::vertices),
                             "(N, 3) float64 view of the vertices, metres (no copy)")
      .def_property_readonly("faces", rows_property<int>(&geometry::Mesh::faces),
                             "(M, 3) int32 view of the faces (no copy)")
      .def_property_readonly(
          "face_parts",
          [](const geometry::Mesh& mesh) {
            return py::array_t<int>(static_cast<py::ssize_t>(mesh.face_parts.size()),
                                    mesh.face_parts.data());
          },
          "(M,) int32 part index of each face (empty: unlabelled)")
      .def_readonly("part_names", &geometry::Mesh::part_names)
      .def("__repr__", [](const geometry::Mesh& mesh) {
        return fmt::format("<tograsp.Mesh {} vertices, {} faces>", mesh.vertices.size(),
                           mesh.faces.size());
      });

  m.def(
      "load_mesh",
      [](const fs::path& file, double scale, bool repair) {
        geometry::MeshLoadOptions o;
        o.scale = scale, o.repair = repair;
        existing(file, "a mesh file");
        py::gil_scoped_release nogil;
        return geometry::load_mesh(file, o);
      },
      py::arg("path"), py::arg("scale") = 1.0, py::arg("repair") = false,
      "A mesh file (OBJ, OFF, PLY, STL, glTF, ... through Assimp), coordinates times `scale` "
      "(file units to metres). FileNotFoundError for a missing file, ValueError for one that "
      "is unreadable, empty or degenerate (unless repair drops zero-area faces).");

  m.def(
      "read_image",
      [](const fs::path& file, const std::string& mode) {
        if (mode != "rgb" && mode != "gray" && mode != "depth")
          throw core::InputError("mode: expected 'rgb', 'gray' or 'depth'");
        existing(file, "an image file");
        cv::Mat img = core::read_image(file, mode == "rgb"    ? cv::IMREAD_COLOR
                                             : mode == "gray" ? cv::IMREAD_GRAYSCALE
                                                              : cv::IMREAD_ANYDEPTH);
        if (mode == "rgb") cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
        if (mode == "depth" && img.depth() != CV_16U && img.depth() != CV_32F)
          throw core::InputError(file.string(), "type", "a 16-bit or float depth image");
        const py::ssize_t h = img.rows, w = img.cols, c = img.channels();
        auto a = img.depth() == CV_16U   ? py::array(py::dtype::of<std::uint16_t>(), {h, w})
                 : img.depth() == CV_32F ? py::array(py::dtype::of<float>(), {h, w})
                 : c == 3                ? py::array(py::dtype::of<std::uint8_t>(), {h, w, c})
                                         : py::array(py::dtype::of<std::uint8_t>(), {h, w});
        const std::size_t row = img.cols * img.elemSize();
        for (int r = 0; r < img.rows; ++r)
          std::memcpy(static_cast<char*>(a.mutable_data()) + r * row, img.ptr(r), row);
        return a;
      },
      py::arg("path"), py::arg("mode") = "rgb",
      "An image file as an array (sizes checked before decoding): 'rgb' (H, W, 3) uint8, 'gray' "
      "(H, W) uint8, or 'depth' (H, W) uint16 or float32 as stored.");

  m.def(
      "import_mesh",
      [](const fs::path& file, const std::string& category, double scale, bool repair, bool force,
         bool flip, std::optional<Eigen::Vector3d> up) {
        const auto reg = objects::CategoryRegistry::builtin();
        const auto& c = reg.get(category, "category");
        geometry::MeshLoadOptions o;
        o.scale = scale, o.repair = repair;
        existing(file, "a mesh file");
        objects::Imported im;
        {
          py::gil_scoped_release nogil;
          im = objects::import_mesh(file, c, o, {force, flip, up});
        }
        py::dict ends;
        ends["contrast"] = im.ends.contrast, ends["sure"] = im.ends.sure;
        ends["cues"] = im.ends.cues, ends["tip_axis"] = objects::axis_text(im.ends.tip_direction);
        return py::make_tuple(im.mesh, Eigen::Matrix4d(im.T_canonical_file.matrix()), ends);
      },
      py::arg("path"), py::arg("category"), py::arg("scale") = 1.0, py::arg("repair") = false,
      py::arg("force") = false, py::arg("flip") = false, py::arg("up") = py::none(),
      "A mesh file brought into the category's canonical frame (`tograsp objects import`, "
      "docs/objects.md): (mesh, T_canonical_file 4x4, ends: dict of contrast, sure, cues, "
      "tip_axis). ValueError when its size does not fit the category (naming the scale it "
      "needs), unless force its shape does not (a fork as a spoon), or its ends are unsure and "
      "neither `up` (the file's 3-vector towards the tip) nor `flip` (turn it end for end) is "
      "given.");

  py::class_<geometry::VoxelGrid>(m, "VoxelGrid", "A binary occupancy grid (n^3), the paper's M_V.")
      .def_property_readonly("n", &geometry::VoxelGrid::n)
      .def_property_readonly(
          "origin", [](const geometry::VoxelGrid& g) { return Eigen::Vector3d(g.frame.origin); },
          "corner of voxel (0, 0, 0), metres")
      .def_property_readonly(
          "voxel_size", [](const geometry::VoxelGrid& g) { return g.frame.voxel_size; },
          "edge length, metres")
      .def_property_readonly(
          "occupancy",
          [](py::object self) {
            auto& g = self.cast<geometry::VoxelGrid&>();
            const py::ssize_t n = g.n();
            return py::array_t<std::uint8_t>({n, n, n}, g.occupancy.data(), self);
          },
          "(n, n, n) uint8 view indexed [x, y, z], 1 inside (no copy)")
      .def("count", &geometry::VoxelGrid::count, "occupied voxels");

  m.def(
      "voxelize",
      [](const geometry::Mesh& mesh, int n, int pad) {
        py::gil_scoped_release nogil;
        return geometry::voxelize_solid(mesh, geometry::fit_frame(geometry::bounds(mesh), n, pad));
      },
      py::arg("mesh"), py::arg("n") = 50, py::arg("pad") = 1,
      "The solid grid of a mesh, scaled to fit as the paper does: the longest side spans n - 2 "
      "pad voxels about the bounding box's centre.");

  m.def(
      "sample_surface",
      [](const geometry::Mesh& mesh, std::size_t count, std::uint64_t seed) {
        using Rows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
        Rows points(static_cast<Eigen::Index>(count), 3), normals(points.rows(), 3);
        {
          py::gil_scoped_release nogil;
          core::Rng rng(seed);
          const auto s = geometry::sample_surface(mesh, count, rng);
          for (Eigen::Index i = 0; i < points.rows(); ++i) {
            points.row(i) = s.points[static_cast<std::size_t>(i)];
            normals.row(i) = s.normals[static_cast<std::size_t>(i)];
          }
        }
        return py::make_tuple(points, normals);
      },
      py::arg("mesh"), py::arg("count"), py::arg("seed") = 1,
      "(points, normals): `count` points drawn uniformly over the surface (faces by area) and "
      "their faces' unit normals, (count, 3) each, the mesh's frame; the same seed, the same "
      "points. ValueError for a mesh without area.");

  m.def(
      "load_object",
      [](const fs::path& library, const std::string& id) {
        existing(library, "a library directory");
        py::gil_scoped_release nogil;
        const auto lib = objects::Library::open(library);
        return lib.load(lib.entry(id)).mesh;
      },
      py::arg("library"), py::arg("id"),
      "A library object's mesh with its part labels (`tograsp objects generate` or `import`), as "
      "every CLI command that takes --lib reads it. FileNotFoundError for a missing library, "
      "ValueError for an unknown id or a bad file.");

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

  py::class_<Models>(m, "Models",
                     "The trained models: TOG-T, TOG-S (per gripper), HOPS, the segmentation, "
                     "the object library and MediaPipe Hands. Each loads on first use and is "
                     "kept; calls from several threads are safe.")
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
          "ValueError for a mesh that does not look like the category (unless force).")
      .def(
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
                  bgr, m8, cv::Rect(hand_box[0], hand_box[1], hand_box[2], hand_box[3]), fov,
                  category);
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
          "the object's pose and the library mesh retrieved (`library`: default models/library).")
      .def(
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
