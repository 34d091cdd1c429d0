#pragma once
/// \file shape_diameter.h
/// \brief Shape diameter function (Shapira, Shamir, Cohen-Or 2008; thesis 4.3.1; SPEC 2),
/// rays cast with Embree.

#include "meshseg/mesh.h"
#include "meshseg/progress.h"

#include <cstdint>

namespace meshseg {

/// Shape-diameter parameters of the features (a model parameter: see FeatureOptions).
struct ShapeDiameterOptions {
  /// Rays per face, default 30 (thesis 4.3.1, SPEC 2).
  int num_rays = 30;
  /// Full opening angle of the inward ray cone, degrees; default 120 (thesis 4.3.1, SPEC 2).
  double cone_angle_degrees = 120.0;
  /// alpha of log(alpha*(s-min)/(max-min)+1)/log(alpha+1), no unit; default 4 (SPEC 2).
  double normalization_alpha = 4.0;
  /// Rays kept within this many std devs of the median length; default 1 (SPEC 2).
  double outlier_deviations = 1.0;
};

struct ShapeDiameter {
  /// #F raw SDF per face, in the input's units. A face none of whose rays has a valid hit (open
  /// meshes) gets the area-weighted mean of the faces that have one (0 if none has).
  VectorXd face_raw;
  /// #V area-weighted mean of face_raw over each vertex's faces, in the input's units.
  VectorXd vertex_raw;
  /// #V vertex_raw normalised over the mesh into [0, 1] with the alpha log curve.
  VectorXd vertex_normalized;
  /// #F 1 where at least one ray of the face had a valid hit.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> face_has_hit;
};

/// \brief Shape diameter of every face and vertex.
/// Per face, `num_rays` rays in a cone around the inward normal (a fixed deterministic pattern,
/// the same for every face), hits on faces that face away from the ray ignored, rays outside
/// one standard deviation of the median length dropped, the rest averaged with weights
/// 1 / (angle to the cone axis), with the axis ray's weight bounded.
/// With a progress: stage shape_diameter, one unit per face.
/// \throw InvalidInput for options out of range.
/// \throw Cancelled when the progress is cancelled.
ShapeDiameter shape_diameter(const Mesh& mesh, const ShapeDiameterOptions& options = {},
                             Progress* progress = nullptr);

/// The ray directions used, in a local frame whose z axis is the cone axis (for tests that
/// predict the SDF of analytic shapes). #rays by 3, unit vectors.
MatrixX3d shape_diameter_ray_directions(const ShapeDiameterOptions& options = {});

/// Weights of the rays of shape_diameter_ray_directions (before normalisation).
VectorXd shape_diameter_ray_weights(const ShapeDiameterOptions& options = {});

}  // namespace meshseg
