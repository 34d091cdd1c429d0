#pragma once
// The border cycles of a face labelling (defined in rig.cpp) and the solids they cap: used by
// the rig's solid axes and enclosed volumes, and by the skeleton's volume centre.

#include "meshseg/mesh.h"

#include <vector>

namespace meshseg::detail {

/// The cycles of each segment's border: the half-edges a -> b of its faces whose other side is in
/// another segment or is a hole, joined into closed vertex loops (every border vertex has as
/// many border half-edges in as out). Loops run the way the segment's faces do. Labels must be
/// 0..num_segments-1.
std::vector<std::vector<std::vector<int>>> border_cycles(const Mesh& mesh, const VectorXi& face_labels,
                                                         int num_segments);

/// Calls add(s, a, b, c) for every triangle of each segment's solid: first the mesh's faces in
/// order (s their label), then over each cycle of each segment's border (`borders`, from
/// border_cycles) a fan to the cycle's centroid against the faces' direction, the cap where a
/// neighbour or a hole is. Two neighbours' caps over their shared cycle cancel, so a union of
/// segments' solids is the solid of their union.
template <class Add>
void for_each_solid_triangle(const Mesh& mesh, const VectorXi& face_labels,
                             const std::vector<std::vector<std::vector<int>>>& borders, Add&& add) {
  const MatrixX3i& F = mesh.faces();
  const MatrixX3d& X = mesh.positions();
  for (int f = 0; f < F.rows(); ++f)
    add(face_labels(f), Eigen::Vector3d(X.row(F(f, 0)).transpose()),
        Eigen::Vector3d(X.row(F(f, 1)).transpose()), Eigen::Vector3d(X.row(F(f, 2)).transpose()));
  for (std::size_t s = 0; s < borders.size(); ++s)
    for (const auto& cycle : borders[s]) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const int u : cycle) c += X.row(u).transpose();
      c /= static_cast<double>(cycle.size());
      for (std::size_t i = 0; i < cycle.size(); ++i)
        add(static_cast<int>(s), Eigen::Vector3d(X.row(cycle[(i + 1) % cycle.size()]).transpose()),
            Eigen::Vector3d(X.row(cycle[i]).transpose()), c);
    }
}

}  // namespace meshseg::detail
