#pragma once
// One native Mesh per (V, F) while the Python layer holds it: load_mesh, edge_features,
// Segmenter and segment() are separate calls on the same arrays, and building the OpenMesh
// connectivity is serial (0.04 s at 25k vertices, 0.2 s at 100k), so each call rebuilding it
// cost several percent of a segmentation end to end.

#include <memory>

#include <pybind11/pybind11.h>

#include "meshseg/mesh.h"

namespace meshseg::python {

/// The mesh of (V, F): a live one built from the same bytes (held by a MeshHandle or by a call
/// still running on another thread) when there is one, else a new one (Mesh::from_arrays, which
/// validates and throws InvalidInput). Thread-safe; call without the GIL.
std::shared_ptr<const Mesh> shared_mesh(const MatrixX3d& V, const MatrixX3i& F);

/// A Python-side owner of a native mesh: while it lives, shared_mesh() of the same V and F
/// returns its mesh instead of building one.
struct MeshHandle {
  std::shared_ptr<const Mesh> mesh;
};

void bind_mesh_handle(pybind11::module_& m);

}  // namespace meshseg::python
