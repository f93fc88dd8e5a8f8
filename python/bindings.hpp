#pragma once
// One function per bound part of the library, as Open3D's pybind/<module>/: each adds its
// classes and functions to the module `tograsp` (tograsp_module.cpp calls them in order).
#include <pybind11/pybind11.h>

#include "models.hpp"

namespace tograsp::python {

namespace py = pybind11;
using ModelsClass = py::class_<Models>;

// Errors as Python exceptions, threads, log level, image files.
void bind_core(py::module_& m);
// Mesh, load_mesh, VoxelGrid, voxelize, sample_surface.
void bind_geometry(py::module_& m);
// import_mesh, load_object.
void bind_objects(py::module_& m);
// Gripper, lift, label_stability.
void bind_sim(py::module_& m);
// Intrinsics, Grasp, GraspResult; the Models class with grasp and regions.
ModelsClass bind_robot(py::module_& m);
// Models.hops.
void bind_hops(ModelsClass& models);
// Models.mine.
void bind_mine(ModelsClass& models);
// The submodule tograsp.hands.
void bind_hands(py::module_& m);

}  // namespace tograsp::python
