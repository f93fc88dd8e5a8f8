// Imported meshes and library objects.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include "tograsp/objects/import.hpp"
#include "tograsp/objects/library.hpp"

#include "bindings.hpp"
#include "conversion.hpp"
#include "tograsp/core/error.hpp"

namespace tograsp::python {

void bind_objects(py::module_& m) {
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
}

}  // namespace tograsp::python
