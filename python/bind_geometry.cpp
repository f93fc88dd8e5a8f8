// Meshes, voxel grids and surface samples.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/core/rng.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/geometry/sampling.hpp"
#include "tograsp/geometry/voxel.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

namespace {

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

}  // namespace

void bind_geometry(py::module_& m) {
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
}

}  // namespace tograsp::python
