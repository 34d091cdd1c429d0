#pragma once
/// \file winding_number.h
/// \brief Generalised winding number of a triangle mesh (Jacobson, Kavan and Sorkine-Hornung
/// 2013, "Robust inside-outside segmentation using generalized winding numbers"): the sum of
/// the signed solid angles of the faces seen from a point, over 4 pi. 1 inside a closed,
/// outward-oriented surface, 0 outside; near holes it varies smoothly in between, so 0.5 is the
/// inside test of an open surface too. Used to keep the rig's bones inside the rest mesh.

#include "meshseg/mesh.h"

namespace meshseg {

/// \brief The winding number of `mesh` (its faces' orientation) at each row of `points`.
/// O(#F) per point, points in parallel. A point on the surface gets the value of one side.
VectorXd winding_numbers(const Mesh& mesh, const MatrixX3d& points);

/// \brief Inside test: |winding number| at least 0.5 (either orientation of the faces).
bool inside_mesh(const Mesh& mesh, const Eigen::Vector3d& point);

}  // namespace meshseg
