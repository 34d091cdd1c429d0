#include "bindings.h"

#include "meshseg/adaboost.h"
#include "meshseg/errors.h"
#include "meshseg/ground_truth.h"
#include "option_fields.h"
#include "shared_mesh.h"
#include "stump_arrays.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace meshseg::python {
namespace {

const std::vector<OptionField<AdaBoostOptions>>& adaboost_option_fields() {
  using O = AdaBoostOptions;
  static const std::vector<OptionField<O>> fields = {
      direct_field("rounds", "boosting rounds T", &O::rounds),
      direct_field("balance_classes", "equal initial mass of positives and negatives",
                   &O::balance_classes),
      direct_field("min_error", "stump error clamp before alpha", &O::min_error),
  };
  return fields;
}

}  // namespace

void bind_learning(py::module_& m) {
  m.def("adaboost_option_defaults", [] { return option_defaults(adaboost_option_fields()); },
        "Default AdaBoost options, read from the C++ AdaBoostOptions struct.");

  m.def(
      "train_adaboost",
      [](const Eigen::Ref<const MatrixXdRow>& X, const Eigen::Ref<const VectorXd>& p,
         const py::dict& options_dict) {
        const auto options = options_from_dict(adaboost_option_fields(), options_dict, "AdaBoost");
        AdaBoostTraining training;
        {
          py::gil_scoped_release release;
          training = train_adaboost(X, p, options);
        }
        const auto n = static_cast<Eigen::Index>(training.model.stumps.size());
        VectorXi feature(n), polarity(n);
        VectorXd threshold(n), alpha(n), stump_error(n), training_error(n), loss(n);
        for (Eigen::Index t = 0; t < n; ++t) {
          const Stump& s = training.model.stumps[t];
          feature(t) = s.feature;
          threshold(t) = s.threshold;
          polarity(t) = s.polarity;
          alpha(t) = s.alpha;
          stump_error(t) = training.rounds[t].stump_error;
          training_error(t) = training.rounds[t].training_error;
          loss(t) = training.rounds[t].exponential_loss;
        }
        py::dict out;
        out["feature"] = feature;
        out["threshold"] = threshold;
        out["polarity"] = polarity;
        out["alpha"] = alpha;
        out["stump_error"] = stump_error;
        out["training_error"] = training_error;
        out["exponential_loss"] = loss;
        out["sort_seconds"] = training.sort_seconds;
        out["boost_seconds"] = training.boost_seconds;
        return out;
      },
      py::arg("X"), py::arg("p"), py::arg("options") = py::dict(),
      "Discrete AdaBoost over decision stumps with soft labels p (thesis 4.3.1, SPEC 3). X must be "
      "a C-contiguous float64 array (it is not copied).");

  m.def(
      "evaluate_boundary_function",
      [](const VectorXi& feature, const VectorXd& threshold, const VectorXi& polarity,
         const VectorXd& alpha, int num_features, const Eigen::Ref<const MatrixXdRow>& X) {
        const BoostedStumps model =
            stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
        py::gil_scoped_release release;
        return evaluate(model, X);
      },
      py::arg("feature"), py::arg("threshold"), py::arg("polarity"), py::arg("alpha"),
      py::arg("num_features"), py::arg("X"),
      "H(x) = sum alpha h / sum alpha in [-1, 1] for every row of X.");

  m.def(
      "weighted_training_error",
      [](const VectorXi& feature, const VectorXd& threshold, const VectorXi& polarity,
         const VectorXd& alpha, int num_features, const Eigen::Ref<const MatrixXdRow>& X,
         const Eigen::Ref<const VectorXd>& p, bool balance_classes) {
        const BoostedStumps model =
            stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
        py::gil_scoped_release release;
        return weighted_training_error(model, X, p, balance_classes);
      },
      py::arg("feature"), py::arg("threshold"), py::arg("polarity"), py::arg("alpha"),
      py::arg("num_features"), py::arg("X"), py::arg("p"), py::arg("balance_classes") = true);

  m.def(
      "edge_boundary_probability",
      [](const MatrixX3d& V, const MatrixX3i& F, const std::vector<VectorXi>& face_labelings) {
        py::gil_scoped_release release;
        return edge_boundary_probability(*shared_mesh(V, F), face_labelings);
      },
      py::arg("V"), py::arg("F"), py::arg("face_labelings"),
      "p(e): fraction of the labelings in which edge e's two faces differ.");
  m.def(
      "edge_boundary_probability_from_vertex_labels",
      [](const MatrixX3d& V, const MatrixX3i& F, const std::vector<VectorXi>& vertex_labelings) {
        py::gil_scoped_release release;
        return edge_boundary_probability_from_vertex_labels(*shared_mesh(V, F),
                                                            vertex_labelings);
      },
      py::arg("V"), py::arg("F"), py::arg("vertex_labelings"),
      "p(e): fraction of the labelings in which edge e's end vertices differ.");
  m.def(
      "read_label_file",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return read_label_file(path);
      },
      py::arg("path"), "One integer label per line; ValueError naming the bad line.");
}

}  // namespace meshseg::python
