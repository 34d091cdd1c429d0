#pragma once
// Shared declarations of the binding files: one small file per native stage, all registered by
// module.cpp (libigl-python-bindings layout).

#include <pybind11/pybind11.h>

namespace meshseg::python {

void bind_progress(pybind11::module_& m);
void bind_mesh(pybind11::module_& m);
void bind_edge_features(pybind11::module_& m);
void bind_learning(pybind11::module_& m);
void bind_segmentation(pybind11::module_& m);
void bind_segmentation_metrics(pybind11::module_& m);
void bind_animation(pybind11::module_& m);

}  // namespace meshseg::python
