#pragma once
// The boundary model as Python holds it (four stump arrays, BoundaryModel in model.py) turned
// into the C++ BoostedStumps, for every binding that evaluates H.

#include "meshseg/adaboost.h"
#include "meshseg/errors.h"

namespace meshseg::python {

inline BoostedStumps stumps_from_arrays(const VectorXi& feature, const VectorXd& threshold,
                                        const VectorXi& polarity, const VectorXd& alpha,
                                        int num_features) {
  const auto n = feature.size();
  if (threshold.size() != n || polarity.size() != n || alpha.size() != n)
    throw InvalidInput("stump arrays feature, threshold, polarity and alpha differ in length");
  BoostedStumps model;
  model.num_features = num_features;
  for (Eigen::Index t = 0; t < n; ++t)
    model.stumps.push_back({feature(t), threshold(t), polarity(t), alpha(t)});
  return model;
}

}  // namespace meshseg::python
