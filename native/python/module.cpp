#include "bindings.h"

PYBIND11_MODULE(_native, m) {
  m.doc() =
      "meshseg native core (C++: OpenMesh, Eigen, Embree, TBB). Use the `meshseg` package, "
      "which checks arrays before they get here.";
  meshseg::python::bind_mesh(m);
  meshseg::python::bind_edge_features(m);
  meshseg::python::bind_learning(m);
  meshseg::python::bind_segmentation(m);
  meshseg::python::bind_segmentation_metrics(m);
}
