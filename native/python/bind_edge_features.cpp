#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <vector>

#include "bindings.h"
#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "option_fields.h"
#include "shared_mesh.h"
#include "stump_arrays.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

const std::vector<OptionField<FeatureOptions>>& feature_option_fields() {
  // The features' parameters (FeatureOptions): a model parameter, recorded in model files.
  static const std::vector<OptionField<FeatureOptions>> fields = {
      nested_field("curvature_smoothing_rings",
                   "rings the vertex curvature tensors are area-averaged over (0 = none); "
                   "default 1 ring (SPEC 2)",
                   &FeatureOptions::curvature, &CurvatureOptions::smoothing_rings),
      nested_field("curvature_smoothing_radius",
                   "also average the curvature tensors over the vertices within this distance, "
                   "fraction of the mesh size; default 0 = rings only (SPEC 2)",
                   &FeatureOptions::curvature, &CurvatureOptions::smoothing_radius),
      nested_field("global_radius_fraction",
                   "geodesic disc radius of the global curvature, fraction of the mesh size; "
                   "default 0.10 (thesis 4.3.1, SPEC 2)",
                   &FeatureOptions::global_curvature, &GlobalCurvatureOptions::radius_fraction),
      nested_field("sdf_num_rays", "shape diameter rays per face; default 30 (thesis 4.3.1)",
                   &FeatureOptions::shape_diameter, &ShapeDiameterOptions::num_rays),
      nested_field("sdf_cone_angle_degrees",
                   "full opening angle of the SDF ray cone, degrees; default 120 (thesis 4.3.1)",
                   &FeatureOptions::shape_diameter, &ShapeDiameterOptions::cone_angle_degrees),
      nested_field("sdf_normalization_alpha",
                   "alpha of the SDF log normalisation, no unit; default 4 (thesis 4.3.1)",
                   &FeatureOptions::shape_diameter, &ShapeDiameterOptions::normalization_alpha),
      nested_field("sdf_outlier_deviations",
                   "SDF rays kept within this many standard deviations of the median length; "
                   "default 1 (Shapira et al. 2008)",
                   &FeatureOptions::shape_diameter, &ShapeDiameterOptions::outlier_deviations),
      direct_field("edge_radius",
                   "radius of the side/ring scopes and the dihedral angle (features in surface "
                   "units), fraction of the mesh size; default 0 = the thesis' one-ring "
                   "features (SPEC 2)",
                   &FeatureOptions::edge_radius),
  };
  return fields;
}

}  // namespace

void bind_edge_features(py::module_& m) {
  m.attr("NUM_EDGE_FEATURES") = kNumEdgeFeatures;
  m.attr("FEATURE_VERSION") = kFeatureVersion;
  m.def("criterion_names", &criterion_names, "Names of the 8 per-vertex criteria, in order.");
  m.def("edge_feature_names", &edge_feature_names, "Names of the 33 edge features, in order.");

  m.def(
      "feature_option_defaults", [] { return option_defaults(feature_option_fields()); },
      "The features' parameters (a model parameter), read from the C++ FeatureOptions struct.");
  m.def(
      "feature_option_help", [] { return option_help(feature_option_fields()); },
      "One line of help per feature parameter, with its default and unit.");

  m.def(
      "edge_features",
      [](const MatrixX3d& V, const MatrixX3i& F, const py::dict& options_dict,
         Progress* progress) {
        const auto options = options_from_dict(feature_option_fields(), options_dict, "feature");
        EdgeFeatures result;
        {
          py::gil_scoped_release release;
          begin_stage(progress, "mesh", 1);
          result = edge_features(*shared_mesh(V, F), options, progress);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        return py::make_tuple(std::move(result.edges), std::move(result.features),
                              std::move(result.vertex_criteria), seconds);
      },
      py::arg("V"), py::arg("F"), py::arg("options") = py::dict(),
      py::arg("progress") = static_cast<Progress*>(nullptr),
      "Edge features of a triangle mesh: returns (E #E by 2, X #E by 33, vertex criteria #V by "
      "8, seconds per stage). progress: a Progress (stages mesh, curvature, global_curvature, "
      "shape_diameter, edge_assembly), or None.");

  m.def(
      "boundary_function",
      [](const MatrixX3d& V, const MatrixX3i& F, const VectorXi& feature,
         const VectorXd& threshold, const VectorXi& polarity, const VectorXd& alpha,
         int num_features, const py::dict& options_dict, Progress* progress) {
        const auto options = options_from_dict(feature_option_fields(), options_dict, "feature");
        const BoostedStumps model =
            stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
        BoundaryFunction result;
        {
          py::gil_scoped_release release;
          begin_stage(progress, "mesh", 1);
          result = boundary_function(*shared_mesh(V, F), model, options, progress);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        return py::make_tuple(std::move(result.edges), std::move(result.H),
                              std::move(result.vertex_criteria), seconds);
      },
      py::arg("V"), py::arg("F"), py::arg("feature"), py::arg("threshold"), py::arg("polarity"),
      py::arg("alpha"), py::arg("num_features"), py::arg("options") = py::dict(),
      py::arg("progress") = static_cast<Progress*>(nullptr),
      "H of every edge under the model's stumps, from features assembled block by block (the "
      "#E by 33 matrix is never held; the values of evaluate_boundary_function(edge_features)): "
      "returns (E #E by 2, H #E, vertex criteria #V by 8, seconds per stage). progress: as "
      "edge_features'.");
}

}  // namespace meshseg::python
