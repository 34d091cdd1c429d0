// The learned score of the loops added from other levels (loop_score.h).
#include "loop_score.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "meshseg/edge_features.h"

namespace meshseg::detail {
namespace {

/// The logistic regression, fitted on the 95 models outside bench/internal_test_models.txt
/// (bench/loop_score_experiment.py --loo-label hurts, these 5 features, partition seed 0; label:
/// leaving the loop out lowers 1 - RI by more than 0.01 points): each feature is standardised by
/// its mean and scale over the 905 training loops, then weighted. Low or convex loops hurt,
/// long ones too.
constexpr AddedLoopFeatures kFeatureMean = {0.27102348, 0.0304782, 0.44208225, -1.29969525,
                                            -0.32927714};
constexpr AddedLoopFeatures kFeatureScale = {0.10729511, 0.19301516, 0.0726772, 0.66153806,
                                             0.33833993};
constexpr AddedLoopFeatures kFeatureWeight = {-0.44204444, -0.41354953, 0.36103374, 0.42891096,
                                              1.19226392};
constexpr double kBias = -2.01143208;
/// An added loop that survives labelling is dropped at this probability of hurting or above:
/// 1 - RI lower than keeping every added loop on each of partition seeds 0, 1, 2 (mean -0.20
/// points chosen-on; 0.5: -0.10), chosen on seed 0 (bench/RESULTS.md, issue 16).
constexpr double kAddedLoopMaxHurtProbability = 0.6;

}  // namespace

AddedLoopFeatures added_loop_features(const Mesh& mesh, const MeshTables& tables,
                                      const VectorXd& H, const VertexPath& loop) {
  double min_h = std::numeric_limits<double>::infinity(), max_h = -min_h;
  for (size_t i = 0; i < loop.size(); ++i) {
    const int e = tables.loop_edge(mesh, loop, i);
    if (e < 0) continue;
    min_h = std::min(min_h, H(e));
    max_h = std::max(max_h, H(e));
  }
  if (!(min_h <= max_h)) min_h = max_h = 0.0;  // no edges: an empty loop
  const double length = path_length(mesh, loop, true);
  const double area = mesh.total_area();
  return {mean_loop_h(mesh, tables, H, loop), min_h, max_h,
          length > 0.0 && area > 0.0 ? std::log(length / std::sqrt(area)) : kFeatureMean[3],
          loop_mean(mesh, tables, loop, [&](int e) { return signed_dihedral_angle(mesh, e); })};
}

double added_loop_hurt_probability(const AddedLoopFeatures& features) {
  double z = kBias;
  for (size_t j = 0; j < features.size(); ++j)
    z += kFeatureWeight[j] * (features[j] - kFeatureMean[j]) / kFeatureScale[j];
  return 1.0 / (1.0 + std::exp(-z));
}

bool added_loop_hurts(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                      const VertexPath& loop) {
  return added_loop_hurt_probability(added_loop_features(mesh, tables, H, loop)) >=
         kAddedLoopMaxHurtProbability;
}

}  // namespace meshseg::detail

namespace meshseg {

double added_loop_hurt_probability(const Mesh& mesh, const VectorXd& H, const VertexPath& loop,
                                   std::vector<double>* features) {
  detail::check_edge_function(mesh, H);
  const detail::MeshTables tables(mesh);
  detail::check_loops(mesh, tables, {loop});
  const auto x = detail::added_loop_features(mesh, tables, H, loop);
  if (features) features->assign(x.begin(), x.end());
  return detail::added_loop_hurt_probability(x);
}

}  // namespace meshseg
