#include "shared_mesh.h"

#include <pybind11/eigen.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <vector>

namespace py = pybind11;

namespace meshseg::python {
namespace {

/// The meshes built so far that may still be alive. Weak: the registry never keeps a mesh
/// alive (nothing is retained once the Python objects and running calls let it go).
struct Registry {
  std::mutex mutex;
  std::vector<std::weak_ptr<const Mesh>> meshes;
};

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: calls may still run at exit
  return *r;
}

template <typename Matrix>
bool same_bytes(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 ||
          std::memcmp(a.data(), b.data(), sizeof(typename Matrix::Scalar) * a.size()) == 0);
}

std::shared_ptr<const Mesh> find(Registry& r, const MatrixX3d& V, const MatrixX3i& F) {
  for (const auto& weak : r.meshes)
    if (auto mesh = weak.lock())
      // Bytes, not values: a mesh built from them is exactly the mesh of these arrays.
      if (same_bytes(mesh->faces(), F) && same_bytes(mesh->positions(), V)) return mesh;
  return nullptr;
}

}  // namespace

std::shared_ptr<const Mesh> shared_mesh(const MatrixX3d& V, const MatrixX3i& F) {
  Registry& r = registry();
  {
    const std::lock_guard<std::mutex> lock(r.mutex);
    if (auto mesh = find(r, V, F)) return mesh;
  }
  // Built outside the lock: two threads with different meshes build at once.
  auto mesh = std::make_shared<const Mesh>(Mesh::from_arrays(V, F));
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.meshes.erase(std::remove_if(r.meshes.begin(), r.meshes.end(),
                                [](const std::weak_ptr<const Mesh>& w) { return w.expired(); }),
                 r.meshes.end());
  if (auto other = find(r, V, F)) return other;  // another thread built the same one meanwhile
  r.meshes.push_back(mesh);
  return mesh;
}

void bind_mesh_handle(py::module_& m) {
  py::class_<MeshHandle>(m, "MeshHandle",
                         "The native mesh of (V, F), built once: while this object lives, "
                         "every call given the same V and F (same bytes) uses it instead of "
                         "building its own.")
      .def(py::init([](const MatrixX3d& V, const MatrixX3i& F) {
             py::gil_scoped_release release;
             return MeshHandle{shared_mesh(V, F)};
           }),
           py::arg("V"), py::arg("F"),
           "Validate and build the mesh (raises ValueError naming what is wrong).")
      .def_property_readonly(
          "num_vertices", [](const MeshHandle& h) { return h.mesh->num_vertices(); })
      .def_property_readonly("num_faces", [](const MeshHandle& h) { return h.mesh->num_faces(); })
      .def_property_readonly("num_edges", [](const MeshHandle& h) { return h.mesh->num_edges(); })
      .def(
          "shares_mesh_with",
          [](const MeshHandle& h, const MeshHandle& other) { return h.mesh == other.mesh; },
          py::arg("other"), "Whether both hold the same native mesh (one build, not two).")
      .def(
          "edges", [](const MeshHandle& h) { return MatrixX2i(h.mesh->edges()); },
          "#E by 2 edges (a < b) in the order features use.");
}

}  // namespace meshseg::python
