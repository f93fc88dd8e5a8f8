// The module's errors, threads, log level and image files.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tograsp/core/image.hpp"
#include "tograsp/core/log.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/nets/runtime.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

void bind_core(py::module_& m) {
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
}

}  // namespace tograsp::python
