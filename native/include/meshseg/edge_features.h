#pragma once
/// \file edge_features.h
/// \brief The 8 per-vertex criteria and the 33 per-edge features of thesis 4.3.1 (SPEC 2).
///
/// Criteria, in this order: k1, k2, gaussian (k1*k2), mean ((k1+k2)/2), shape_index
/// ((2/pi) atan((k1+k2)/(k1-k2))), curvedness (sqrt((k1^2+k2^2)/2)), global_curvature,
/// shape_diameter (normalised to [0, 1]).
///
/// Edge e = (a, b) with faces (a, b, c) and (b, a, d) has side vertices c and d. Its features,
/// in this order:
///   for each criterion C:  C_side_sum = C(c)+C(d),  C_side_absdiff = |C(c)-C(d)|
///   for each criterion C:  C_ring_sum, C_ring_absdiff, the same with C(c), C(d) replaced by the
///                          means over the neighbours of c (resp. d) other than a and b
///   dihedral_angle: angle between the two face normals in radians, negative where concave.
/// A boundary edge (one face) takes its only side vertex for both sides and dihedral angle 0.
///
/// With FeatureOptions::edge_radius = r > 0 (features in surface units: the same names, values
/// that do not change much when the mesh is refined), with m the edge's midpoint, s the unit
/// normal to the edge in the plane of its faces' mean normal (towards c), and c' (resp. d') the
/// vertex reached by walking from c (d) towards m + r s (m - r s), never onto a or b:
///   side scope: the vertex-area-weighted mean over the vertices within r / 2 of c' (d');
///   ring scope: the same within r of c' (d'), c' (d') left out; the thesis' ring of c (d)
///               when c' = c (d) and that disc holds only c's neighbours;
///   dihedral_angle: sum over the edges at the vertices within r of m (and at a, b) of signed
///               dihedral angle times the edge's length inside the ball of radius r around m,
///               over 2 r: the mean angle crossed per unit length (a crease of angle t gives t
///               at any resolution).
/// On a coarse mesh (edges longer than 2 r) these are the thesis values.

#include "meshseg/curvature.h"
#include "meshseg/global_curvature.h"
#include "meshseg/adaboost.h"
#include "meshseg/mesh.h"
#include "meshseg/progress.h"
#include "meshseg/shape_diameter.h"

#include <string>
#include <utility>
#include <vector>

namespace meshseg {

constexpr int kNumCriteria = 8;
constexpr int kNumEdgeFeatures = 4 * kNumCriteria + 1;
/// Bumped whenever a change to any feature stage changes its values: feature caches and model
/// files record it, so stale features are recomputed rather than mixed with new ones.
constexpr int kFeatureVersion = 1;

/// Names of the 8 per-vertex criteria, in column order of EdgeFeatures::vertex_criteria.
const std::vector<std::string>& criterion_names();
/// Names of the 33 edge features, in column order of EdgeFeatures::features.
const std::vector<std::string>& edge_feature_names();

/// The parameters of the 33 features: the paper's values, part of a trained model rather than a
/// user setting. A model file records them (training.feature_options) and is applied only to
/// features computed with the same values; changing one means training a new model.
struct FeatureOptions {
  CurvatureOptions curvature;
  GlobalCurvatureOptions global_curvature;
  ShapeDiameterOptions shape_diameter;
  /// Surface radius of side/ring scopes and angle, fraction of Mesh::scale(); default 0 (thesis).
  double edge_radius = 0.0;
};

struct EdgeFeatures {
  MatrixX2i edges;              ///< #E by 2 (a < b), Mesh::edges()
  MatrixXdRow features;         ///< #E by 33, columns as edge_feature_names()
  MatrixXdRow vertex_criteria;  ///< #V by 8, columns as criterion_names()
  /// Wall-clock seconds per stage: curvature, global_curvature, shape_diameter, edge_assembly.
  std::vector<std::pair<std::string, double>> seconds;
};

/// \brief Signed dihedral angle of edge e: the angle between its two face normals (0 when flat,
/// pi/2 on a cube edge), positive where convex, negative where concave, 0 on a boundary edge.
double signed_dihedral_angle(const Mesh& mesh, int edge);

/// \brief The 8 criteria per vertex and the 33 features per edge.
/// \throw InvalidInput for options.edge_radius negative or not finite.
/// Invariant to rigid motion and uniform scale of the input (everything is computed on the
/// normalised mesh). With a progress: stages curvature, global_curvature, shape_diameter,
/// edge_assembly.
/// \throw Cancelled when the progress is cancelled.
EdgeFeatures edge_features(const Mesh& mesh, const FeatureOptions& options = {},
                           Progress* progress = nullptr);

/// \brief edge_features() of another pose of a mesh whose pose-invariant criteria are known:
/// the curvature criteria are computed on `mesh`, the global_curvature and shape_diameter
/// columns are copied from `reference_criteria` (the vertex_criteria of a reference pose with
/// the same connectivity). Both are intrinsic by design: the SDF is pose-oblivious (Shapira et
/// al. 2008) and the global curvature averages over a geodesic disc, which a near-isometric
/// (articulated) motion keeps; they are also 80% of edge_features()' time. Used for animated
/// meshes (animation.h); `seconds` holds curvature and edge_assembly only.
/// \throw InvalidInput if reference_criteria is not #V by 8, or options.edge_radius > 0 (the
///   per-frame edge features of animation.cpp are the thesis' one-ring ones).
EdgeFeatures edge_features_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                                 const FeatureOptions& options = {});

/// \brief The vertex_criteria of edge_features_posed() alone (no edge features).
/// \throw InvalidInput if reference_criteria is not #V by 8, or options.edge_radius > 0.
MatrixXdRow vertex_criteria_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                                  const FeatureOptions& options = {});

/// \brief vertex_criteria_posed() (the same values) into C, resized to #V by 8, with the
/// curvature buffers of `workspace`: for one frame after another, nothing allocated per frame.
/// \throw InvalidInput if reference_criteria is not #V by 8, or options.edge_radius > 0.
void vertex_criteria_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                           const FeatureOptions& options, CurvatureWorkspace& workspace,
                           MatrixXdRow& C);

/// \brief Rows [begin, end) of the 33 edge features from vertex criteria C (#V by 8) into
/// `features` (end - begin by 33): the assembly step of edge_features(), for callers that
/// consume the features block by block (animation.cpp evaluates H per block, so the #E by 33
/// matrix of a 100k-vertex frame, 80 MB, is never written).
void assemble_edge_features(const Mesh& mesh, const MatrixXdRow& C, int begin, int end,
                            Eigen::Ref<MatrixXdRow> features);

/// The learned boundary function of every edge and what it was computed from.
struct BoundaryFunction {
  MatrixX2i edges;              ///< #E by 2 (a < b), Mesh::edges()
  VectorXd H;                   ///< #E, evaluate(model, features), in [-1, 1]
  MatrixXdRow vertex_criteria;  ///< #V by 8, columns as criterion_names()
  /// Wall-clock seconds per stage: those of edge_features(), edge_assembly including H.
  std::vector<std::pair<std::string, double>> seconds;
};

/// \brief evaluate(model, edge_features(mesh, options, progress).features) (the same values)
/// with the edges' features assembled and evaluated block by block, so that the #E by 33
/// matrix (1.3 GB at 1.6M vertices) is never held. Throws as edge_features() and evaluate().
BoundaryFunction boundary_function(const Mesh& mesh, const BoostedStumps& model,
                                   const FeatureOptions& options = {},
                                   Progress* progress = nullptr);

}  // namespace meshseg
