#include "bindings.h"

#include "meshseg/errors.h"

#include <tbb/global_control.h>


namespace {

/// The thread limit set from Python; TBB keeps it while the object lives. Deliberately never
/// destroyed at exit: static destructors may run after TBB's own clean-up.
tbb::global_control* thread_limit = nullptr;

}  // namespace

PYBIND11_MODULE(_native, m) {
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
