#pragma once
// The angle between two parts' rotations: how far one part turns against the other between the
// reference frame and a frame (the bend test of motion cuts and merging, skeleton.h).

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace meshseg::detail {

/// A part bends when two neighbouring pieces of it turn against each other by at least this
/// angle in some frame (radians; 20 degrees, issue 17: knees, elbows, neck, tail).
constexpr double kBendAngle = 20.0 * 3.14159265358979323846 / 180.0;

/// The angle (radians, 0..pi) of the rotation Ra^T Rb (= of Rb Ra^T).
inline double relative_angle(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const double c = 0.5 * ((Ra.transpose() * Rb).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace meshseg::detail
