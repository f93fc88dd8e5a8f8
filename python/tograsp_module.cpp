// The Python module `tograsp` (docs/python.md): the robot side, meshes, voxel grids, regions,
// HOPS and the real-image hand detector on NumPy arrays. Arrays are read in place when their
// dtype and layout allow; the GIL is released while C++ works; InputError becomes ValueError,
// IoError and missing files OSError.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "tograsp/core/log.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp/nets/runtime.hpp"

using namespace tograsp::python;
namespace core = tograsp::core;
namespace nets = tograsp::nets;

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

  bind_core(m);
  bind_geometry(m);
  bind_objects(m);
  bind_sim(m);
  ModelsClass models = bind_robot(m);
  bind_hops(models);
  bind_mine(models);
  bind_hands(m);
}
