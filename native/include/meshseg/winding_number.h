#pragma once
/// \file winding_number.h
/// \brief Generalised winding number of a triangle mesh (Jacobson, Kavan and Sorkine-Hornung
/// 2013, "Robust inside-outside segmentation using generalized winding numbers"): the sum of
/// the signed solid angles of the faces seen from a point, over 4 pi. 1 inside a closed,
/// outward-oriented surface, 0 outside; near holes it varies smoothly in between, so 0.5 is the
/// inside test of an open surface too. Used to keep the rig's bones inside the rest mesh.

#include "meshseg/mesh.h"

#include <memory>
#include <utility>
#include <vector>

namespace meshseg {

/// A point is inside when its |winding number| is at least this (either face orientation).
constexpr double kInsideWindingNumber = 0.5;

/// \brief The winding number of a mesh at many points, summed over a tree of its faces: a
/// cluster whose bounding box the point is outside of contributes the solid angle of the fan
/// from the box's centre over the cluster's boundary edges, which equals the cluster's own
/// (the two differ by a closed surface the point is outside of), so far fewer terms are summed
/// than there are faces. The same value as the sum over the faces up to rounding (about
/// 1e-14), not an approximation. Built once per mesh (O(#F log #F)); keeps a copy of the
/// positions and faces; safe to query from several threads.
class WindingNumberTree {
 public:
  explicit WindingNumberTree(const Mesh& mesh);
  ~WindingNumberTree();
  WindingNumberTree(const WindingNumberTree&) = delete;
  WindingNumberTree& operator=(const WindingNumberTree&) = delete;
  /// The winding number at `point`.
  double operator()(const Eigen::Vector3d& point) const;
  /// inside_mesh()'s test: |winding number| at least kInsideWindingNumber.
  bool inside(const Eigen::Vector3d& point) const;
  /// Whether the tree is of a mesh with exactly these positions and faces.
  bool built_from(const Mesh& mesh) const;

 private:
  struct Node;
  MatrixX3d V_;
  MatrixX3i F_;
  std::vector<int> order_;  // faces, each node's a contiguous range
  std::vector<Node> nodes_;  // depth first, the root first
  std::vector<std::pair<int, int>> cap_;  // each node's boundary edges (directed)
};

/// \brief A WindingNumberTree of `mesh`: the one another caller still holds for the same
/// positions and faces (compared by value), else a new one. A stage that makes several inside
/// tests holds one for its duration, so that the stages it calls share it instead of each
/// building its own (the build is O(#F log #F), serial). Thread-safe.
std::shared_ptr<const WindingNumberTree> shared_winding_number_tree(const Mesh& mesh);

/// \brief The winding number of `mesh` (its faces' orientation) at each row of `points`.
/// Points in parallel; from 8 points on through a WindingNumberTree (a held one,
/// shared_winding_number_tree), else O(#F) per point. A point on the surface gets the value of
/// one side.
VectorXd winding_numbers(const Mesh& mesh, const MatrixX3d& points);

/// \brief Inside test: |winding number| at least kInsideWindingNumber.
bool inside_mesh(const Mesh& mesh, const Eigen::Vector3d& point);

/// \brief Per row of `points`, whether it is outside `mesh` (the negation of inside_mesh's
/// test), from winding_numbers().
Eigen::Array<bool, Eigen::Dynamic, 1> outside_mesh(const Mesh& mesh, const MatrixX3d& points);

}  // namespace meshseg
