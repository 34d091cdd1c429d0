#include "bindings.h"

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <functional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace meshseg::python {
namespace {

/// One tunable field of FeatureOptions as Python sees it: a flat keyword name, and access to
/// the field. The defaults Python reports are read from a default-constructed FeatureOptions,
/// so they are never typed twice.
struct OptionField {
  const char* name;
  const char* help;
  std::function<py::object(const FeatureOptions&)> get;
  std::function<void(FeatureOptions&, const py::handle&)> set;
};

template <typename Group, typename Value>
OptionField field(const char* name, const char* help, Group FeatureOptions::*group,
                  Value Group::*member) {
  return {name, help,
          [=](const FeatureOptions& o) { return py::cast(o.*group.*member); },
          [=](FeatureOptions& o, const py::handle& value) {
            o.*group.*member = value.cast<Value>();
          }};
}

const std::vector<OptionField>& feature_option_fields() {
  static const std::vector<OptionField> fields = {
      field("curvature_smoothing_rings", "rings the curvature tensor is averaged over",
            &FeatureOptions::curvature, &CurvatureOptions::smoothing_rings),
      field("global_radius_fraction",
            "geodesic disc radius of the global curvature, fraction of the bbox diagonal",
            &FeatureOptions::global_curvature, &GlobalCurvatureOptions::radius_fraction),
      field("sdf_num_rays", "rays per face of the shape diameter function",
            &FeatureOptions::shape_diameter, &ShapeDiameterOptions::num_rays),
      field("sdf_cone_angle_degrees", "opening angle of the SDF ray cone",
            &FeatureOptions::shape_diameter, &ShapeDiameterOptions::cone_angle_degrees),
      field("sdf_normalization_alpha", "alpha of the SDF log normalisation",
            &FeatureOptions::shape_diameter, &ShapeDiameterOptions::normalization_alpha),
      field("sdf_outlier_deviations", "SDF rays kept within this many std devs of the median",
            &FeatureOptions::shape_diameter, &ShapeDiameterOptions::outlier_deviations),
  };
  return fields;
}

FeatureOptions feature_options_from_dict(const py::dict& given) {
  FeatureOptions options;
  const auto& fields = feature_option_fields();
  for (const auto& [key, value] : given) {
    const std::string name = py::str(key);
    auto it = std::find_if(fields.begin(), fields.end(),
                           [&](const OptionField& f) { return name == f.name; });
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += std::string(known.empty() ? "" : ", ") + f.name;
      throw InvalidInput("unknown feature option '" + name + "' (known: " + known + ")");
    }
    try {
      it->set(options, value);
    } catch (const py::cast_error&) {
      throw InvalidInput("feature option '" + name + "' has the wrong type (" +
                         std::string(py::str(py::type::of(value))) + ")");
    }
  }
  return options;
}

}  // namespace

void bind_edge_features(py::module_& m) {
  m.attr("NUM_EDGE_FEATURES") = kNumEdgeFeatures;
  m.attr("FEATURE_VERSION") = kFeatureVersion;
  m.def("criterion_names", &criterion_names, "Names of the 8 per-vertex criteria, in order.");
  m.def("edge_feature_names", &edge_feature_names, "Names of the 33 edge features, in order.");

  m.def(
      "feature_option_defaults",
      [] {
        const FeatureOptions defaults;
        py::dict out;
        for (const auto& f : feature_option_fields()) out[f.name] = f.get(defaults);
        return out;
      },
      "Default feature options, read from the C++ FeatureOptions struct.");
  m.def(
      "feature_option_help",
      [] {
        py::dict out;
        for (const auto& f : feature_option_fields()) out[f.name] = f.help;
        return out;
      },
      "One line of help per feature option.");

  m.def(
      "edge_features",
      [](const MatrixX3d& V, const MatrixX3i& F, const py::dict& options_dict) {
        const FeatureOptions options = feature_options_from_dict(options_dict);
        EdgeFeatures result;
        {
          py::gil_scoped_release release;
          const Mesh mesh = Mesh::from_arrays(V, F);
          result = edge_features(mesh, options);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        return py::make_tuple(std::move(result.edges), std::move(result.features),
                              std::move(result.vertex_criteria), seconds);
      },
      py::arg("V"), py::arg("F"), py::arg("options") = py::dict(),
      "Edge features of a triangle mesh: returns (E #E by 2, X #E by 33, vertex criteria #V by "
      "8, seconds per stage).");
}

}  // namespace meshseg::python
