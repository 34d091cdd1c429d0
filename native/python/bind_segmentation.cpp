#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "meshseg/segmentation.h"
#include "option_fields.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

const std::vector<OptionField<SegmentationOptions>>& segmentation_option_fields() {
  using O = SegmentationOptions;
  static const std::vector<OptionField<O>> fields = {
      nested_field("threshold", "interest edges have H above this (thesis 4.4.5)", &O::regions,
                   &InterestRegionOptions::threshold),
      nested_field("min_region_edges", "smaller interest regions are dropped as noise", &O::regions,
                   &InterestRegionOptions::min_region_edges),
      nested_field("levels", "thresholds tried, from levels_below steps under `threshold` up; "
                   "the one whose boundaries carry the most H is kept (1: `threshold` only)",
                   &O::level_selection, &LevelSelectionOptions::levels),
      nested_field("level_step", "step between the thresholds tried", &O::level_selection,
                   &LevelSelectionOptions::step),
      nested_field("levels_below", "how many of the levels lie below `threshold` (levels > 1)",
                   &O::level_selection, &LevelSelectionOptions::levels_below),
      nested_field("added_loop_min_mean_h",
                   "loops of other levels with at least this mean H join the kept level's "
                   "(above 1: none)",
                   &O::level_selection, &LevelSelectionOptions::added_loop_min_mean_h),
      nested_field("completion_distance_weight", "w_d of the completion cost", &O::completion,
                   &ContourCompletionOptions::distance_weight),
      nested_field("completion_normal_weight", "w_n of the completion cost", &O::completion,
                   &ContourCompletionOptions::normal_weight),
      nested_field("completion_feature_weight", "w_e of the completion cost", &O::completion,
                   &ContourCompletionOptions::feature_weight),
      nested_field("completion_avoid_rings", "rings the closing path keeps from the contour",
                   &O::completion, &ContourCompletionOptions::avoid_rings),
      nested_field("snake_alpha", "snake length weight", &O::snake, &SnakeOptions::alpha),
      nested_field("snake_beta", "snake curvature weight", &O::snake, &SnakeOptions::beta),
      nested_field("snake_external_weight", "snake weight of -H", &O::snake,
                   &SnakeOptions::external_weight),
      nested_field("snake_max_iterations", "snake iterations at most", &O::snake,
                   &SnakeOptions::max_iterations),
      nested_field("snake_max_drift_rings", "rings the snake may drift from its start",
                   &O::snake, &SnakeOptions::max_drift_rings),
      direct_field("use_snake", "run the snake", &O::use_snake),
      nested_field("snake_length_unit_edges", "unit of snake lengths in mean edge lengths",
                   &O::snake, &SnakeOptions::length_unit_edges),
      direct_field("min_part_compactness",
                   "drop loops whose smaller side is a patch smaller than this many discs",
                   &O::min_part_compactness),
      direct_field("max_loop_dihedral_angle",
                   "drop loops whose mean signed dihedral angle is above this (convex; "
                   "pi or more: keep all)",
                   &O::max_loop_dihedral_angle),
      direct_field("min_contour_fraction",
                   "drop open contours shorter than this fraction of their completed loop",
                   &O::min_contour_fraction),
      direct_field("parallel_loop_distance",
                   "drop loops this close (radii) alongside a stronger one, each along the other",
                   &O::parallel_loop_distance),
      direct_field("min_segment_area", "merge segments below this fraction of the area",
                   &O::min_segment_area),
  };
  return fields;
}

}  // namespace

void bind_segmentation(py::module_& m) {
  m.def(
      "segmentation_option_defaults", [] { return option_defaults(segmentation_option_fields()); },
      "Default segmentation options, read from the C++ SegmentationOptions struct.");
  m.def(
      "segment",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXd& H, const py::dict& options_dict,
         const std::vector<EdgeSet>& user_regions) {
        const auto options =
            options_from_dict(segmentation_option_fields(), options_dict, "segmentation");
        Segmentation result;
        {
          py::gil_scoped_release release;
          const Mesh mesh = Mesh::from_arrays(V, F);
          result = segment(mesh, H, options, user_regions);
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
      "The on-line segmentation pipeline from H (one value per edge, mesh_edges order).");
}

}  // namespace meshseg::python
