#include "bindings.h"

#include "meshseg/segmentation_metrics.h"
#include "shared_mesh.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace meshseg::python {

void bind_segmentation_metrics(py::module_& m) {
  m.def(
      "evaluate_segmentation",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXi& segmentation,
         const std::vector<VectorXi>& ground_truths, double expected_pri) {
        std::vector<NamedScore> scores;
        {
          py::gil_scoped_release release;
          scores = evaluate_segmentation(*shared_mesh(V, F), segmentation, ground_truths,
                                         expected_pri);
        }
        py::dict out;
        for (const auto& [name, value] : scores) out[py::str(name)] = value;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("segmentation"), py::arg("ground_truths"),
      py::arg("expected_pri") = -1.0,
      "All Princeton metrics of a face segmentation against a model's human segmentations, each "
      "averaged over the humans; NPRI only when expected_pri (the corpus baseline) is given.");

  m.def(
      "segmentation_metrics",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& metric : segmentation_metrics())
          out.emplace_back(metric.name, metric.heading);
        return out;
      },
      "(name, column heading) of every metric evaluate_segmentation() reports, in order.");

  m.def(
      "random_region_growing_segmentation",
      [](const MatrixX3d& V, const MatrixX3i& F, int num_segments, std::uint64_t seed) {
        py::gil_scoped_release release;
        return random_region_growing_segmentation(*shared_mesh(V, F), num_segments, seed);
      },
      py::arg("V"), py::arg("F"), py::arg("num_segments"), py::arg("seed") = 0,
      "Random segmentation into num_segments connected parts (thesis 3.3.4).");

  m.def(
      "expected_probabilistic_rand_index",
      [](const std::vector<std::tuple<MatrixX3d, MatrixX3i, std::vector<VectorXi>>>& corpus,
         int samples_per_model, std::uint64_t seed) {
        py::gil_scoped_release release;
        std::vector<Mesh> meshes;
        meshes.reserve(corpus.size());
        for (const auto& [V, F, truths] : corpus) meshes.push_back(Mesh::from_arrays(V, F));
        std::vector<BaselineModel> models;
        for (size_t i = 0; i < corpus.size(); ++i) {
          RandomBaselineOptions options;
          options.samples_per_model = samples_per_model;
          options.seed = seed + i;
          const auto& truths = std::get<2>(corpus[i]);
          models.push_back(
              {&meshes[i], truths, random_baseline_segmentations(meshes[i], truths, options)});
        }
        return expected_probabilistic_rand_index(models);
      },
      py::arg("corpus"), py::arg("samples_per_model") = 1, py::arg("seed") = 0,
      "E[3D-PRI] of random region-growing segmentations over a corpus of (V, F, ground truths), "
      "the baseline of 3D-NPRI (thesis 3.3.4).");

  m.def(
      "rand_index_error",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXi& a, const VectorXi& b) {
        py::gil_scoped_release release;
        return rand_index_error(*shared_mesh(V, F), a, b);
      },
      py::arg("V"), py::arg("F"), py::arg("segmentation"), py::arg("ground_truth"));
}

}  // namespace meshseg::python
