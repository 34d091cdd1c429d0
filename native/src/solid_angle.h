// The signed solid angle of a triangle seen from a point: winding_number.cpp's sums, and the
// root's test in skeleton.cpp (a segment's capped solid about the volume centre).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace meshseg::detail {

/// The signed solid angle of triangle (pa, pb, pc) seen from p, by Van Oosterom and Strackee's
/// half-angle atan2 form (4 pi times the triangle's winding number at p).
inline double solid_angle(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb,
                          const Eigen::Vector3d& pc, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = pa - p, b = pb - p, c = pc - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double det = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(det, den);
}

/// 4 pi: a closed surface's solid angle about a point inside it.
constexpr double kFourPi = 4.0 * 3.14159265358979323846;

}  // namespace meshseg::detail
