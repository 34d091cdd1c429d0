#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <tuple>

#include "bindings.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"

namespace py = pybind11;

namespace meshseg::python {

void bind_mesh(py::module_& m) {
  m.def(
      "validate_mesh",
      [](const MatrixX3d& V, const MatrixX3i& F) {
        const Mesh mesh = Mesh::from_arrays(V, F);
        // A C++ tuple: it becomes a Python object only after the GIL is taken back.
        return std::make_tuple(mesh.num_vertices(), mesh.num_edges(), mesh.num_faces());
      },
      py::arg("V"), py::arg("F"),
      "Validate a triangle mesh (#V by 3 float64, #F by 3 int32); returns (#V, #E, #F) or "
      "raises ValueError naming what is wrong.",
      py::call_guard<py::gil_scoped_release>());

  m.def(
      "mesh_edges",
      [](const MatrixX3d& V, const MatrixX3i& F) {
        return MatrixX2i(Mesh::from_arrays(V, F).edges());
      },
      py::arg("V"), py::arg("F"), "#E by 2 edges (a < b) in the order features use.",
      py::call_guard<py::gil_scoped_release>());

  m.def(
      "load_mesh_file",
      [](const std::string& path) {
        LoadedMesh loaded;
        {
          py::gil_scoped_release release;
          loaded = load_mesh_file(path);
          Mesh::from_arrays(loaded.V, loaded.F);  // validate: a bad file fails at load time
        }
        return py::make_tuple(loaded.V, loaded.F, loaded.face_source);
      },
      py::arg("path"),
      "Read an OFF/OBJ/PLY file, triangulate polygons and validate the mesh; returns (V, F, "
      "face_source) where face_source[t] is the file polygon triangle t comes from.");
}

}  // namespace meshseg::python
