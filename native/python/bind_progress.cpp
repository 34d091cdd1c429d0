#include <pybind11/stl.h>

#include "bindings.h"
#include "meshseg/progress.h"

namespace py = pybind11;

namespace meshseg::python {

void bind_progress(py::module_& m) {
  // The Python wrappers (features.py, segmentation.py) turn it into their package's
  // errors.Cancelled: in the Blender extension two copies of the package share this module.
  py::register_exception<Cancelled>(m, "Cancelled", PyExc_RuntimeError);

  py::class_<Progress>(m, "Progress",
                       "Progress and cancellation of one native call (edge_features, segment): "
                       "pass it as `progress`, read state() or call cancel() from another "
                       "thread; the call then raises Cancelled within a fraction of a second.")
      .def(py::init<>())
      .def("cancel", &Progress::cancel,
           "Stop the work at its next check (it raises Cancelled); stays set.")
      .def_property_readonly("cancelled", &Progress::cancelled, "Whether cancel() was called.")
      .def(
          "state", [](const Progress& progress) { return progress.state(); },
          "(stage, fraction of the stage done in [0, 1]); stage is '' before the first.");
}

}  // namespace meshseg::python
