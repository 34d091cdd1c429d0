#include <pybind11/stl.h>

#include <string>

#include "bindings.h"
#include "meshseg/progress.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

/// The Python class meshseg::Cancelled becomes: the package's errors.Cancelled when the module
/// is loaded as part of it (always, through `import meshseg`), else a class of its own. Kept
/// for the process' life (never released: no Python call after the interpreter ends).
PyObject* cancelled_type = nullptr;

PyObject* find_cancelled_type(py::module_& m) {
  const std::string name = py::str(m.attr("__name__"));
  const auto dot = name.rfind('.');
  if (dot != std::string::npos) {
    try {
      py::object type = py::module_::import((name.substr(0, dot) + ".errors").c_str())
                            .attr("Cancelled");
      return type.release().ptr();
    } catch (const py::error_already_set&) {
      // A package without errors.Cancelled: the module's own class below.
    }
  }
  return py::exception<Cancelled>(m, "Cancelled", PyExc_RuntimeError).release().ptr();
}

}  // namespace

void bind_progress(py::module_& m) {
  cancelled_type = find_cancelled_type(m);
  m.attr("Cancelled") = py::handle(cancelled_type);
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const Cancelled& cancelled) {
      PyErr_SetString(cancelled_type, cancelled.what());
    }
  });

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
