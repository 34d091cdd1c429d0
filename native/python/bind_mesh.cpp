#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <tuple>

#include "bindings.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"
#include "shared_mesh.h"

namespace py = pybind11;

namespace meshseg::python {

void bind_mesh(py::module_& m) {
  bind_mesh_handle(m);
  m.def(
      "validate_mesh",
      [](const MatrixX3d& V, const MatrixX3i& F) {
        const auto mesh = shared_mesh(V, F);
        // A C++ tuple: it becomes a Python object only after the GIL is taken back.
        return std::make_tuple(mesh->num_vertices(), mesh->num_edges(), mesh->num_faces());
      },
      py::arg("V"), py::arg("F"),
      "Validate a triangle mesh (#V by 3 float64, #F by 3 int32); returns (#V, #E, #F) or "
      "raises ValueError naming what is wrong.",
      py::call_guard<py::gil_scoped_release>());

  m.def(
      "mesh_edges",
      [](const MatrixX3d& V, const MatrixX3i& F) {
        return MatrixX2i(shared_mesh(V, F)->edges());
      },
      py::arg("V"), py::arg("F"), "#E by 2 edges (a < b) in the order features use.",
      py::call_guard<py::gil_scoped_release>());

  m.def(
      "load_mesh_file",
      [](const std::string& path, bool with_handle) -> py::tuple {
        LoadedMesh loaded;
        MeshHandle handle;
        {
          py::gil_scoped_release release;
          loaded = load_mesh_file(path);
          handle.mesh = shared_mesh(loaded.V, loaded.F);  // validate: a bad file fails here
        }
        if (with_handle)
          return py::make_tuple(loaded.V, loaded.F, loaded.face_source, std::move(handle));
        return py::make_tuple(loaded.V, loaded.F, loaded.face_source);
      },
      py::arg("path"), py::arg("with_handle") = false,
      "Read an OFF/OBJ/PLY file, triangulate polygons and validate the mesh; returns (V, F, "
      "face_source) where face_source[t] is the file polygon triangle t comes from, and with "
      "with_handle the MeshHandle of the mesh built to validate it as a fourth item.");
}

}  // namespace meshseg::python
