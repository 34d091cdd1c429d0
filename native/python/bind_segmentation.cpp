#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "meshseg/errors.h"
#include "meshseg/segment_merging.h"
#include "meshseg/segmentation.h"
#include "option_fields.h"
#include "shared_mesh.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

const std::vector<OptionField<SegmentationOptions>>& segmentation_option_fields() {
  using O = SegmentationOptions;
  static const std::vector<OptionField<O>> fields = {
      direct_field("threshold",
                   "Interest edges have H above this (H in [-1, 1]; lower = more segments); "
                   "default 0",
                   &O::threshold),
      direct_field("levels",
                   "Thresholds tried, 0.05 apart from two steps under the threshold up; the one "
                   "whose boundaries carry the most H is kept (1: the threshold alone); default 10",
                   &O::levels),
      nested_field("snake_alpha", "Weight of the snake's length term; default 0.2", &O::snake,
                   &SnakeOptions::alpha),
      nested_field("snake_beta", "Weight of the snake's bending term; default 0.8", &O::snake,
                   &SnakeOptions::beta),
      direct_field("use_snake", "Refine the boundaries with the snake; default on",
                   &O::use_snake),
      direct_field("keep_convex_loops",
                   "Keep boundaries along convex surface (motion boundaries); default off",
                   &O::keep_convex_loops),
      direct_field("score_added_loops",
                   "Drop the loops added from other levels that a learned score says make the "
                   "segmentation worse; default on",
                   &O::score_added_loops),
      direct_field("max_band_height",
                   "A segment between two or more boundaries, thinner than this many boundary "
                   "radii (a band on a thin part), loses its weakest one; default 0.5 (0: off)",
                   &O::max_band_height),
      direct_field("merge_weak_boundaries",
                   "Merge adjacent segments whose boundary a learned score says humans would not "
                   "cut, weakest first; default on",
                   &O::merge_weak_boundaries),
      direct_field("thesis_pipeline",
                   "Run the thesis' pipeline alone: one level, no loop filters, no added loops, "
                   "no merge of small segments; default off",
                   &O::thesis_pipeline),
  };
  return fields;
}

/// Labels of face labels 0 .. n-1 (n: the largest + 1); the stage checks the range.
Labels labels_of(const VectorXi& face_labels) {
  Labels labels;
  labels.face_labels = face_labels;
  labels.num_segments = face_labels.size() ? face_labels.maxCoeff() + 1 : 0;
  return labels;
}

}  // namespace

void bind_segmentation(py::module_& m) {
  m.def(
      "segmentation_option_defaults", [] { return option_defaults(segmentation_option_fields()); },
      "Default segmentation options, read from the C++ SegmentationOptions struct.");
  m.def(
      "segmentation_option_help", [] { return option_help(segmentation_option_fields()); },
      "One line of help per segmentation option (default included).");
  m.def(
      "segmentation_level_thresholds",
      [](const py::dict& options_dict) {
        return level_thresholds(
            options_from_dict(segmentation_option_fields(), options_dict, "segmentation"));
      },
      py::arg("options") = py::dict(), "The thresholds segment() tries with these options.");
  m.def(
      "segmentation_level_loops",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, double threshold,
         const py::dict& options_dict) {
        const auto options =
            options_from_dict(segmentation_option_fields(), options_dict, "segmentation");
        py::gil_scoped_release release;
        const auto held = shared_mesh(V, F);
        const Mesh& mesh = *held;
        return level_loops(mesh, H, threshold, options).boundary_loops;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("threshold"),
      py::arg("options") = py::dict(),
      "One level's closed loops before labelling (level_loops; stage of segment()).");
  m.def(
      "segmentation_label_loops",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H,
         const std::vector<VertexPath>& loops, const py::dict& options_dict) {
        const auto options =
            options_from_dict(segmentation_option_fields(), options_dict, "segmentation");
        Segmentation s;
        s.boundary_loops = loops;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          label_loops(mesh, H, options, s);
        }
        py::dict out;
        out["face_labels"] = s.labels.face_labels;
        out["num_segments"] = s.labels.num_segments;
        out["boundary_loops"] = s.boundary_loops;
        out["boundary_evidence"] = s.boundary_evidence;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("loops"), py::arg("options") = py::dict(),
      "Labels of closed loops in decreasing priority (label_loops; stage of segment()).");
  m.def(
      "segmentation_added_loop_score",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, const VertexPath& loop) {
        double probability = 0.0;
        std::vector<double> features;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          probability = added_loop_hurt_probability(mesh, H, loop, &features);
        }
        py::dict out;
        out["hurt_probability"] = probability;
        out["features"] = features;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("loop"),
      "The learned score of a loop added from another level (added_loop_hurt_probability): "
      "hurt_probability and the features it reads (mean, min, max H, log(length / sqrt(area)), "
      "mean signed dihedral angle).");
  m.def(
      "segmentation_boundaries",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, const VectorXi& face_labels) {
        std::vector<SegmentBoundary> boundaries;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          boundaries = segment_boundaries(mesh, H, labels_of(face_labels));
        }
        Eigen::MatrixXi pairs(boundaries.size(), 2);
        Eigen::MatrixXd features(boundaries.size(), kSegmentBoundaryFeatures);
        for (size_t i = 0; i < boundaries.size(); ++i) {
          pairs(i, 0) = boundaries[i].a;
          pairs(i, 1) = boundaries[i].b;
          for (int j = 0; j < kSegmentBoundaryFeatures; ++j) features(i, j) = boundaries[i].features[j];
        }
        py::dict out;
        out["pairs"] = pairs;
        out["features"] = features;
        out["cut_probability"] = [&] {
          const auto score = default_boundary_cut_score();
          VectorXd p(boundaries.size());
          for (size_t i = 0; i < boundaries.size(); ++i)
            p(i) = boundary_cut_probability(score, boundaries[i].features);
          return p;
        }();
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("face_labels"),
      "The boundaries between adjacent segments (segment_boundaries): pairs (a < b), features "
      "(mean, min, max H, mean signed dihedral, log(length / sqrt(smaller area)), log area "
      "fractions of the smaller and larger side, neighbour counts and length share) and the "
      "default score's cut_probability.");
  m.def(
      "segmentation_boundary_merges",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, const VectorXi& face_labels,
         double max_cut_probability, const py::object& score_dict, double small_max_area_fraction,
         int small_min_neighbours, double small_max_cut_probability) {
        BoundaryCutScore score = default_boundary_cut_score();
        if (!score_dict.is_none()) {
          const auto d = score_dict.cast<py::dict>();
          const auto take = [&](const char* key, SegmentBoundaryFeatures& x) {
            const auto v = d[key].cast<std::vector<double>>();
            if (v.size() != x.size()) throw InvalidInput(std::string("score: wrong length of ") + key);
            std::copy(v.begin(), v.end(), x.begin());
          };
          take("mean", score.mean);
          take("scale", score.scale);
          take("weight", score.weight);
          score.bias = d["bias"].cast<double>();
        }
        std::vector<SegmentMerge> merges;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          merges = weak_boundary_merges(
              mesh, H, labels_of(face_labels), score, max_cut_probability, {},
              {small_max_area_fraction, small_min_neighbours, small_max_cut_probability});
        }
        py::list out;
        for (const auto& m : merges) out.append(py::make_tuple(m.a, m.b, m.cut_probability));
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("face_labels"),
      py::arg("max_cut_probability"), py::arg("score") = py::none(),
      py::arg("small_max_area_fraction") = 0.0, py::arg("small_min_neighbours") = 2,
      py::arg("small_max_cut_probability") = 0.0,
      "The greedy merges of weak_boundary_merges, [(a, b, cut_probability)], with the default "
      "score or {mean, scale, weight, bias}; small_*: its SmallSegmentBar (default off; "
      "segment() uses default_small_segment_bar: 0.03, 2, 0.6).");
  m.def(
      "segment",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, const py::dict& options_dict,
         const std::vector<EdgeSet>& user_regions, Progress* progress) {
        const auto options =
            options_from_dict(segmentation_option_fields(), options_dict, "segmentation");
        Segmentation result;
        {
          py::gil_scoped_release release;
          begin_stage(progress, "mesh", 1);
          result = segment(*shared_mesh(V, F), H, options, user_regions, progress);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        py::dict out;
        out["face_labels"] = result.labels.face_labels;
        out["vertex_labels"] = result.labels.vertex_labels;
        out["num_segments"] = result.labels.num_segments;
        out["boundary_loops"] = result.boundary_loops;
        out["warnings"] = result.warnings;
        out["num_regions"] = result.num_regions;
        out["threshold"] = result.threshold;
        out["boundary_evidence"] = result.boundary_evidence;
        out["added_loops"] = result.added_loops;
        out["seconds"] = seconds;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("H"), py::arg("options") = py::dict(),
      py::arg("user_regions") = std::vector<EdgeSet>{},
      py::arg("progress") = static_cast<Progress*>(nullptr),
      "The on-line segmentation pipeline from H (one value per edge, mesh_edges order). "
      "progress: a Progress (stages mesh, segmentation), or None.");
}

}  // namespace meshseg::python
