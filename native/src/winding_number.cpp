// Generalised winding number (winding_number.h): the solid angle of each triangle by Van
// Oosterom and Strackee's formula (1983), summed over the faces; WindingNumberTree sums the
// same solid angles with far clusters of faces replaced by the fan over their boundary.
#include "meshseg/winding_number.h"

#include "solid_angle.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

using detail::kFourPi;
using detail::solid_angle;
/// Faces per leaf of the tree.
constexpr int kLeafFaces = 16;
/// Points of one winding_numbers() call from which the tree is built (its build costs about
/// as much as this many points' sums over the faces).
constexpr Eigen::Index kTreePoints = 8;

double winding_number_at(const Mesh& mesh, const Eigen::Vector3d& p) {
  const MatrixX3d& V = mesh.positions();
  const MatrixX3i& F = mesh.faces();
  double sum = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    sum += solid_angle(V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                        V.row(F(f, 2)).transpose(), p);
  return sum / kFourPi;
}

/// The boundary chain of a set of faces: directed edges with their multiplicity, edges that
/// cancel (an edge and its reverse) removed; sorted by (min, max) vertex.
using DirectedEdge = std::pair<int, int>;
std::vector<DirectedEdge> cancelled(std::vector<DirectedEdge> edges) {
  const auto key = [](const DirectedEdge& e) { return std::minmax(e.first, e.second); };
  std::sort(edges.begin(), edges.end(),
            [&](const DirectedEdge& x, const DirectedEdge& y) { return key(x) < key(y); });
  std::vector<DirectedEdge> out;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    int net = 0;  // copies along (min -> max) minus copies against
    const auto k = key(edges[i]);
    for (; j < edges.size() && key(edges[j]) == k; ++j)
      net += edges[j].first < edges[j].second ? 1 : -1;
    for (int c = 0; c < std::abs(net); ++c)
      out.push_back(net > 0 ? DirectedEdge{k.first, k.second} : DirectedEdge{k.second, k.first});
    i = j;
  }
  return out;
}

}  // namespace

struct WindingNumberTree::Node {
  Eigen::Vector3d lo, hi;  // bounding box of the faces' vertices
  int first = 0, count = 0;  // faces order_[first, first + count)
  int left = -1, right = -1;  // children (-1: a leaf)
  int cap_first = 0, cap_count = 0;  // boundary edges cap_[cap_first, + cap_count)
};

WindingNumberTree::~WindingNumberTree() = default;

WindingNumberTree::WindingNumberTree(const Mesh& mesh)
    : V_(mesh.positions()), F_(mesh.faces()) {
  const int nf = static_cast<int>(F_.rows());
  order_.resize(nf);
  std::iota(order_.begin(), order_.end(), 0);
  if (nf == 0) return;
  MatrixX3d centroid(nf, 3);
  for (int f = 0; f < nf; ++f)
    centroid.row(f) = (V_.row(F_(f, 0)) + V_.row(F_(f, 1)) + V_.row(F_(f, 2))) / 3.0;
  // Median splits along the longest side of the centroids' box, depth first; each node's
  // boundary is its children's with the shared edges cancelled.
  std::vector<std::vector<DirectedEdge>> boundary;
  const auto build = [&](auto&& self, int first, int count) -> int {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    boundary.emplace_back();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo, clo = lo, chi = hi;
    for (int i = first; i < first + count; ++i) {
      const int f = order_[i];
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(V_.row(F_(f, k)).transpose());
        hi = hi.cwiseMax(V_.row(F_(f, k)).transpose());
      }
      clo = clo.cwiseMin(centroid.row(f).transpose());
      chi = chi.cwiseMax(centroid.row(f).transpose());
    }
    std::vector<DirectedEdge> edges;
    int left = -1, right = -1;
    if (count <= kLeafFaces) {
      for (int i = first; i < first + count; ++i) {
        const int f = order_[i];
        for (int k = 0; k < 3; ++k) edges.emplace_back(F_(f, k), F_(f, (k + 1) % 3));
      }
    } else {
      int axis = 0;
      (chi - clo).maxCoeff(&axis);
      const int half = count / 2;
      std::nth_element(order_.begin() + first, order_.begin() + first + half,
                       order_.begin() + first + count,
                       [&](int a, int b) { return centroid(a, axis) < centroid(b, axis); });
      left = self(self, first, half);
      right = self(self, first + half, count - half);
      edges = boundary[left];
      edges.insert(edges.end(), boundary[right].begin(), boundary[right].end());
      std::vector<DirectedEdge>().swap(boundary[left]);
      std::vector<DirectedEdge>().swap(boundary[right]);
    }
    boundary[id] = cancelled(std::move(edges));
    Node& node = nodes_[id];
    node.lo = lo, node.hi = hi, node.first = first, node.count = count;
    node.left = left, node.right = right;
    node.cap_first = static_cast<int>(cap_.size());
    node.cap_count = static_cast<int>(boundary[id].size());
    cap_.insert(cap_.end(), boundary[id].begin(), boundary[id].end());
    return id;
  };
  build(build, 0, nf);
}

double WindingNumberTree::operator()(const Eigen::Vector3d& p) const {
  double sum = 0.0;
  if (nodes_.empty()) return 0.0;
  std::array<int, 128> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const bool outside = (p.array() < node.lo.array()).any() || (p.array() > node.hi.array()).any();
    if (outside && node.cap_count <= node.count) {
      // p is outside the box of the faces and of the fan from the box's centre over their
      // boundary; the faces minus the fan are a closed surface inside the box, whose winding
      // number at p is 0: the faces' solid angle is the fan's.
      const Eigen::Vector3d apex = 0.5 * (node.lo + node.hi);
      for (int i = node.cap_first; i < node.cap_first + node.cap_count; ++i)
        sum += solid_angle(apex, V_.row(cap_[i].first).transpose(),
                            V_.row(cap_[i].second).transpose(), p);
    } else if (node.left < 0 || top + 2 > static_cast<int>(stack.size())) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int f = order_[i];
        sum += solid_angle(V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                            V_.row(F_(f, 2)).transpose(), p);
      }
    } else {
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
  }
  return sum / kFourPi;
}

bool WindingNumberTree::inside(const Eigen::Vector3d& point) const {
  return std::abs((*this)(point)) >= kInsideWindingNumber;
}

bool WindingNumberTree::built_from(const Mesh& mesh) const {
  return V_.rows() == mesh.positions().rows() && F_.rows() == mesh.faces().rows() &&
         V_ == mesh.positions() && F_ == mesh.faces();
}

std::shared_ptr<const WindingNumberTree> shared_winding_number_tree(const Mesh& mesh) {
  // The trees some caller holds (weak: a tree lives only as long as one does).
  static std::mutex mutex;
  static std::vector<std::weak_ptr<const WindingNumberTree>> live;
  {
    std::lock_guard<std::mutex> lock(mutex);
    live.erase(std::remove_if(live.begin(), live.end(), [](const auto& w) { return w.expired(); }),
               live.end());
    for (const auto& weak : live)
      if (auto tree = weak.lock(); tree && tree->built_from(mesh)) return tree;
  }
  auto tree = std::make_shared<const WindingNumberTree>(mesh);  // built outside the lock
  std::lock_guard<std::mutex> lock(mutex);
  live.push_back(tree);
  return tree;
}

VectorXd winding_numbers(const Mesh& mesh, const MatrixX3d& points) {
  VectorXd w(points.rows());
  if (points.rows() >= kTreePoints) {
    const std::shared_ptr<const WindingNumberTree> shared = shared_winding_number_tree(mesh);
    const WindingNumberTree& tree = *shared;
    tbb::parallel_for(Eigen::Index{0}, points.rows(),
                      [&](Eigen::Index i) { w(i) = tree(points.row(i).transpose()); });
    return w;
  }
  tbb::parallel_for(Eigen::Index{0}, points.rows(), [&](Eigen::Index i) {
    w(i) = winding_number_at(mesh, points.row(i).transpose());
  });
  return w;
}

bool inside_mesh(const Mesh& mesh, const Eigen::Vector3d& point) {
  return std::abs(winding_number_at(mesh, point)) >= kInsideWindingNumber;
}

Eigen::Array<bool, Eigen::Dynamic, 1> outside_mesh(const Mesh& mesh, const MatrixX3d& points) {
  return winding_numbers(mesh, points).array().abs() < kInsideWindingNumber;
}

}  // namespace meshseg
