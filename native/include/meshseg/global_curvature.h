#pragma once
/// \file global_curvature.h
/// \brief Global curvature (thesis 4.3.1, after Lai et al. 2008; SPEC 2): the mean curvature
/// averaged, area-weighted, over the geodesic disc around each vertex whose radius is 10% of
/// the mesh size (Mesh::scale(), the rotation-invariant stand-in for the bounding-box diagonal).
///
/// Computation (details and measured accuracy in global_curvature.cpp): the exact definition,
/// one truncated Dijkstra per vertex, is too slow (~1500 vertices per disc on a 25k-vertex
/// mesh), so the disc means are computed exactly, in parallel, at a greedy geodesic net of
/// centres spaced 0.15 R apart (~8% of the vertices on Princeton meshes) and interpolated to
/// every vertex by a weighted least-squares linear fit through the centres within 0.225 R
/// geodesic distance. Against the exact definition on Princeton 284 the median error is 0.3%
/// and the maximum 6% of the global curvature's range.

#include "meshseg/mesh.h"
#include "meshseg/progress.h"

namespace meshseg {

/// Global-curvature parameters of the features (a model parameter: see FeatureOptions).
struct GlobalCurvatureOptions {
  /// Geodesic disc radius, fraction of Mesh::scale(); default 0.10 (thesis 4.3.1, SPEC 2).
  double radius_fraction = 0.10;
};

/// \brief Area-weighted mean of `mean_curvature` over the geodesic disc of each vertex.
/// \param mean_curvature #V per-vertex mean curvature (of the normalised mesh).
/// \return #V global curvature. Geodesic distance is measured along the mesh, so the disc never
///   leaks across a gap into another part or another connected component.
/// \param progress stage global_curvature, one unit per disc centre (nullptr: none).
/// \throw InvalidInput if mean_curvature does not have one value per vertex.
/// \throw Cancelled when the progress is cancelled.
VectorXd global_curvature(const Mesh& mesh, const VectorXd& mean_curvature,
                          const GlobalCurvatureOptions& options = {},
                          Progress* progress = nullptr);

}  // namespace meshseg
