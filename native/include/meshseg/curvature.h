#pragma once
/// \file curvature.h
/// \brief Principal curvatures per vertex (thesis 4.3.1, SPEC 2): Rusinkiewicz's per-face
/// curvature tensor (Rusinkiewicz 2004, "Estimating curvatures and their derivatives on
/// triangle meshes"), averaged over a small neighbourhood for robustness.
///
/// Sign convention: curvature is positive where the surface bends away from its normal, so
/// a sphere with outward normals has K1 = K2 = 1/r > 0 and a concave crease of an outward-
/// oriented closed mesh has K2 < 0 (the minima rule). Values are those of the normalised mesh
/// (unit Mesh::scale()); multiply by 1 / Mesh::scale() for input units.

#include "meshseg/mesh.h"

#include <memory>

namespace meshseg {

/// Curvature parameters of the features (a model parameter: see FeatureOptions).
struct CurvatureOptions {
  /// Rings the vertex tensors are area-averaged over (0 = none); default 1 ring (SPEC 2).
  int smoothing_rings = 1;
  /// Also average within this distance, fraction of Mesh::scale(); default 0 (rings only).
  double smoothing_radius = 0.0;
};

struct PrincipalCurvatures {
  VectorXd k1;     ///< #V maximum principal curvature
  VectorXd k2;     ///< #V minimum principal curvature (k1 >= k2)
  MatrixX3d dir1;  ///< #V by 3 unit direction of k1
  MatrixX3d dir2;  ///< #V by 3 unit direction of k2
};

/// \brief Principal curvatures and directions of every vertex.
/// A vertex with no faces gets 0 curvature and zero directions.
PrincipalCurvatures principal_curvatures(const Mesh& mesh, const CurvatureOptions& options = {});

/// \brief k1 and k2 of principal_curvatures() (the same values) without the directions (dir1
/// and dir2 are left empty): the per-frame features of an animation need only these.
PrincipalCurvatures principal_curvature_values(const Mesh& mesh,
                                               const CurvatureOptions& options = {});

namespace detail {
struct CurvatureBuffers;
}

/// The buffers of principal_curvature_values() kept from one call to the next (the frames of
/// an animation: about 45 MB per 100k-vertex frame, otherwise allocated and first written per
/// frame). One workspace serves one call at a time.
class CurvatureWorkspace {
 public:
  CurvatureWorkspace();
  ~CurvatureWorkspace();
  CurvatureWorkspace(CurvatureWorkspace&&) noexcept;
  CurvatureWorkspace& operator=(CurvatureWorkspace&&) noexcept;

 private:
  friend const PrincipalCurvatures& principal_curvature_values(const Mesh&,
                                                               const CurvatureOptions&,
                                                               CurvatureWorkspace&);
  std::unique_ptr<detail::CurvatureBuffers> buffers_;
};

/// \brief principal_curvature_values() (the same values, bit for bit) in the buffers of
/// `workspace`; the result lives in the workspace until its next call.
const PrincipalCurvatures& principal_curvature_values(const Mesh& mesh,
                                                      const CurvatureOptions& options,
                                                      CurvatureWorkspace& workspace);

}  // namespace meshseg
