#pragma once
/// \file loop_score.h
/// \brief A learned score for the loops other levels add to the kept level's (not in the
/// thesis): a logistic regression on five features of the loop, trained on which added loops
/// lower the Rand index error when left out (bench/loop_score_experiment.py, label "hurts").

#include <array>

#include "segmentation_internal.h"

namespace meshseg::detail {

/// Length-weighted mean H, minimum H, maximum H along the loop, log(loop length / sqrt(mesh
/// area)), and the length-weighted mean signed dihedral angle (radians, > 0 convex, as
/// signed_dihedral_angle), in this order.
using AddedLoopFeatures = std::array<double, 5>;

AddedLoopFeatures added_loop_features(const Mesh& mesh, const MeshTables& tables,
                                      const VectorXd& H, const VertexPath& loop);

/// Probability that the loop, added to the others, makes the segmentation worse.
double added_loop_hurt_probability(const AddedLoopFeatures& features);

/// Whether segment() drops the added loop: added_loop_hurt_probability at or above
/// kAddedLoopMaxHurtProbability.
bool added_loop_hurts(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                      const VertexPath& loop);

}  // namespace meshseg::detail
