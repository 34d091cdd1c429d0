#include "bindings.h"

#include "meshseg/errors.h"
#include "meshseg/segmentation_metrics.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>

namespace py = pybind11;

namespace meshseg::python {

void bind_segmentation_metrics(py::module_& m) {
  m.def(
      "evaluate_segmentation",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXi& segmentation,
         const std::vector<VectorXi>& ground_truths, double expected_pri) {
        if (ground_truths.empty()) throw InvalidInput("no ground-truth segmentation given");
        py::dict out;
        double ri = 0, cd = 0, hd = 0, rm = 0, rf = 0, gce = 0, lce = 0, overlap = 0, pri = 0,
               npri = std::numeric_limits<double>::quiet_NaN();
        int finite_cd = 0;
        {
          py::gil_scoped_release release;
          const Mesh mesh = Mesh::from_arrays(V, F);
          // Each metric is averaged over the model's human segmentations (SPEC 5).
          for (const auto& truth : ground_truths) {
            ri += rand_index_error(mesh, segmentation, truth);
            const double c = cut_discrepancy(mesh, segmentation, truth);
            if (std::isfinite(c)) {
              cd += c;
              ++finite_cd;
            }
            const auto h = hamming_distance(mesh, segmentation, truth);
            hd += h.distance;
            rm += h.missing_rate;
            rf += h.false_alarm_rate;
            const auto ce = consistency_error(mesh, segmentation, truth);
            gce += ce.gce;
            lce += ce.lce;
            overlap += overlap_index(mesh, segmentation, truth);
          }
          pri = probabilistic_rand_index(mesh, segmentation, ground_truths);
          if (expected_pri >= 0)
            npri = normalized_probabilistic_rand_index(mesh, segmentation, ground_truths,
                                                       expected_pri);
        }
        const double k = static_cast<double>(ground_truths.size());
        out["rand_index_error"] = ri / k;
        // A segmentation with no cut against humans with cuts has an infinite CD: such pairs are
        // left out of the mean and counted, as the benchmark cannot average infinities.
        out["cut_discrepancy"] =
            finite_cd ? cd / finite_cd : std::numeric_limits<double>::infinity();
        out["cut_discrepancy_infinite_pairs"] = static_cast<int>(ground_truths.size()) - finite_cd;
        out["hamming_distance"] = hd / k;
        out["hamming_missing_rate"] = rm / k;
        out["hamming_false_alarm_rate"] = rf / k;
        out["gce"] = gce / k;
        out["lce"] = lce / k;
        out["overlap_index"] = overlap / k;
        out["pri"] = pri;
        out["npri"] = npri;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("segmentation"), py::arg("ground_truths"),
      py::arg("expected_pri") = -1.0,
      "All Princeton metrics of a face segmentation against a model's human segmentations, each "
      "averaged over the humans; NPRI only when expected_pri (the corpus baseline) is given.");

  m.def(
      "random_region_growing_segmentation",
      [](const MatrixX3d& V, const MatrixX3i& F, int num_segments, std::uint64_t seed) {
        py::gil_scoped_release release;
        return random_region_growing_segmentation(Mesh::from_arrays(V, F), num_segments, seed);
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
        return rand_index_error(Mesh::from_arrays(V, F), a, b);
      },
      py::arg("V"), py::arg("F"), py::arg("segmentation"), py::arg("ground_truth"));
}

}  // namespace meshseg::python
