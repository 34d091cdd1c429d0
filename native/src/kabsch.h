#pragma once
// Weighted rigid fits (Kabsch 1976) from additive sufficient statistics: the statistics of a
// union of vertex sets are the sums of theirs, so merging segments and fitting transforms per
// segment and frame never revisit the vertices. Private to native/src (skeleton.cpp, rig.cpp).

#include <Eigen/Core>
#include <Eigen/SVD>

#include <algorithm>

namespace meshseg::detail {

/// Sums over weighted point pairs (x in the reference frame, y in another frame).
struct RigidStats {
  double w = 0.0;
  Eigen::Vector3d sx = Eigen::Vector3d::Zero(), sy = Eigen::Vector3d::Zero();
  double sxx = 0.0, syy = 0.0;
  Eigen::Matrix3d sxy = Eigen::Matrix3d::Zero();  ///< sum w x y^T

  void add(double weight, const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    w += weight;
    sx += weight * x;
    sy += weight * y;
    sxx += weight * x.squaredNorm();
    syy += weight * y.squaredNorm();
    sxy += weight * x * y.transpose();
  }
  RigidStats& operator+=(const RigidStats& o) {
    w += o.w;
    sx += o.sx;
    sy += o.sy;
    sxx += o.sxx;
    syy += o.syy;
    sxy += o.sxy;
    return *this;
  }
};

struct RigidFit {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double residual = 0.0;  ///< sum w |R x + t - y|^2 at the optimum
};

/// The rotation and translation minimising sum w |R x + t - y|^2 (no reflection). With no
/// weight, the identity.
inline RigidFit fit_rigid(const RigidStats& s) {
  RigidFit fit;
  if (!(s.w > 0.0)) return fit;
  const Eigen::Vector3d cx = s.sx / s.w, cy = s.sy / s.w;
  const Eigen::Matrix3d M = s.sxy - s.w * cx * cy.transpose();  // sum w x' y'^T
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Vector3d D(1.0, 1.0, d);
  fit.R = svd.matrixV() * D.asDiagonal() * svd.matrixU().transpose();
  fit.t = cy - fit.R * cx;
  const Eigen::Vector3d sigma = svd.singularValues();
  const double varx = s.sxx - s.w * cx.squaredNorm(), vary = s.syy - s.w * cy.squaredNorm();
  fit.residual = std::max(0.0, varx + vary - 2.0 * (sigma(0) + sigma(1) + d * sigma(2)));
  return fit;
}

}  // namespace meshseg::detail
