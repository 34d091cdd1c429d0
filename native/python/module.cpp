#include "bindings.h"

#include "meshseg/errors.h"

#include <tbb/global_control.h>

#include <string>


namespace {

/// The thread limit set from Python; TBB keeps it while the object lives. Deliberately never
/// destroyed at exit: static destructors may run after TBB's own clean-up.
tbb::global_control* thread_limit = nullptr;

/// pybind11 before 2.12 reads numpy's array descriptors with numpy 1's layout, so with numpy 2
/// the first array passed in would crash the process (Debian 12's pybind11 is 2.10; the wheel
/// is built with PyPI's). Refuse to load instead, saying why.
void refuse_numpy_it_cannot_read() {
#if PYBIND11_VERSION_HEX < 0x020C0000
  const auto version = pybind11::module_::import("numpy").attr("__version__").cast<std::string>();
  if (std::stoi(version.substr(0, version.find('.'))) >= 2)
    throw pybind11::import_error(
        "meshseg's native module was built with pybind11 " PYBIND11_TOSTRING(
            PYBIND11_VERSION_MAJOR) "." PYBIND11_TOSTRING(PYBIND11_VERSION_MINOR) ", which "
        "cannot read numpy 2 arrays, and this Python has numpy " + version +
        ": rebuild it with pybind11 >= 2.12 (scripts/build_wheel.sh does) or use numpy < 2");
#endif
}

}  // namespace

PYBIND11_MODULE(_native, m) {
  refuse_numpy_it_cannot_read();
  m.doc() =
      "meshseg native core (C++: OpenMesh, Eigen, Embree, TBB). Use the `meshseg` package, "
      "which checks arrays before they get here.";
  m.def(
      "set_max_threads",
      [](int threads) {
        if (threads < 0) throw meshseg::InvalidInput("threads must be >= 0 (0: all cores)");
        delete thread_limit;
        thread_limit = nullptr;
        if (threads > 0)
          thread_limit = new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                                 static_cast<size_t>(threads));
      },
      pybind11::arg("threads"),
      "Limit the native code to this many threads (0: all cores), e.g. when several processes "
      "share the machine.");
  meshseg::python::bind_progress(m);
  meshseg::python::bind_mesh(m);
  meshseg::python::bind_edge_features(m);
  meshseg::python::bind_learning(m);
  meshseg::python::bind_segmentation(m);
  meshseg::python::bind_segmentation_metrics(m);
  meshseg::python::bind_animation(m);
}
