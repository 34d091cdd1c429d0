// Segment merging and the kinematic skeleton (skeleton.h); motion cuts are in
// segment_split.cpp. Measurements: bench/RESULTS.md.
#include "meshseg/skeleton.h"

#include "border_cycles.h"
#include "solid_angle.h"
#include "kabsch.h"
#include "meshseg/errors.h"
#include "meshseg/winding_number.h"
#include "relative_rotation.h"
#include "segment_labels.h"
#include "union_find.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <utility>

namespace meshseg {
namespace {

/// Segments with less than this fraction of the mesh's area are merged into the neighbour they
/// share the longest border with: where contours cross, the segmentation leaves slivers of a
/// few faces, each of which would become a joint.
constexpr double kSliverAreaFraction = 0.01;

constexpr double kInfinityArea = std::numeric_limits<double>::infinity();

/// A joint moves from its boundary's centroid towards the centre its two segments turn about;
/// the pull back to the centroid has the weight kJointMisfitPrior (sigma / rho)^2 +
/// kJointPriorFloor, sigma the two parts' RMS rigid-fit misfit near the joint and rho the
/// boundary's mean radius, against the sum over the frames of the squared turn (radians) between
/// the two parts: a joint bent far in many frames by parts that move rigidly goes to the centre,
/// one between parts that deform (skinned blends, a torso that bends elsewhere) stays nearer the
/// boundary the geometry drew. 20: cheburashka and cow (bench/RESULTS.md); 10
/// leaves cow's worst joint at 6.5%, 30 cheburashka's at 6.2% of the diagonal.
constexpr double kJointMisfitPrior = 20.0;
/// The pull's least weight: along a hinge's axis, where the motion does not say where the joint
/// is, it stays level with the centroid.
constexpr double kJointPriorFloor = 1e-4;
/// A joint moves at most this fraction of the diagonal from its boundary's centroid.
constexpr double kMaxJointCentreShift = 0.1;
/// The two motions are fitted to their segments' vertices weighted by a Gaussian of the distance
/// to the boundary's centroid, of this many times the boundary's mean radius (0.5 and 2 put
/// cow's or cheburashka's worst joint further off).
constexpr double kJointFitRadius = 1.0;
constexpr int kJointBisections = 20;

using LabelPair = std::pair<int, int>;

LabelPair ordered(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

double edge_length(const Mesh& mesh, int e) {
  return (mesh.positions().row(mesh.edges()(e, 0)) - mesh.positions().row(mesh.edges()(e, 1)))
      .norm();
}

/// Face areas in input units.
VectorXd input_face_areas(const Mesh& mesh) {
  return mesh.face_areas() * (mesh.scale() * mesh.scale());
}

/// Border length (input units) between every pair of different labels that touch.
std::map<LabelPair, double> border_lengths(const Mesh& mesh, const std::vector<int>& label) {
  std::map<LabelPair, double> border;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0 || label[f0] == label[f1]) continue;
    border[ordered(label[f0], label[f1])] += edge_length(mesh, e);
  }
  return border;
}

/// Small segments into the neighbour with the longest common border, smallest first.
void merge_slivers(const Mesh& mesh, std::vector<int>& label) {
  const int nf = mesh.num_faces();
  const VectorXd& A = mesh.face_areas();
  const double total = A.sum();
  for (;;) {
    const int n = *std::max_element(label.begin(), label.end()) + 1;
    std::vector<double> area(n, 0.0);
    for (int f = 0; f < nf; ++f) area[label[f]] += A(f);
    const auto border = border_lengths(mesh, label);
    int smallest = -1;
    for (int l = 0; l < n; ++l)
      if (area[l] > 0.0 && area[l] < kSliverAreaFraction * total &&
          (smallest < 0 || area[l] < area[smallest])) {
        // Only a segment that has a neighbour can be merged.
        bool has_neighbour = false;
        for (const auto& [pair, len] : border)
          if (pair.first == l || pair.second == l) has_neighbour = true;
        if (has_neighbour) smallest = l;
      }
    if (smallest < 0) break;
    int target = -1;
    double longest = -1.0;
    for (const auto& [pair, len] : border) {
      if (pair.first != smallest && pair.second != smallest) continue;
      const int other = pair.first == smallest ? pair.second : pair.first;
      if (len > longest) longest = len, target = other;
    }
    for (int& l : label)
      if (l == smallest) l = target;
  }
}

/// Whether two segments turn against each other by kBendAngle in some frame (a joint that bends
/// in few frames of many leaves a small RMS residual; its motion cut must not be merged back).
bool bend_between(const std::vector<detail::RigidStats>& a, const std::vector<detail::RigidStats>& b) {
  for (std::size_t k = 0; k < a.size(); ++k)
    if (detail::relative_angle(detail::fit_rigid(a[k]).R, detail::fit_rigid(b[k]).R) >=
        detail::kBendAngle)
      return true;
  return false;
}

/// Segments that move as one, greedily, least residual first. Rigid-fit statistics per segment
/// and frame are additive, so a merge costs a sum; the union is merged when one rigid motion
/// fits it within `tolerance` (input units, RMS) and the two do not bend against each other (nor
/// lie on either side of one of `kept_edges`).
void merge_rigid_neighbours(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                            double tolerance, const std::vector<int>& kept_edges,
                            std::vector<int>& label) {
  const int K = static_cast<int>(frames.rows()), nf = mesh.num_faces();
  const Labels current = detail::renumbered(mesh, label);
  const int S = current.num_segments, nv = mesh.num_vertices();
  for (int f = 0; f < nf; ++f) label[f] = current.face_labels(f);
  std::vector<std::vector<detail::RigidStats>> stats(S, std::vector<detail::RigidStats>(K));
  const MatrixX3d& X = mesh.positions();
  const VectorXd& w = mesh.vertex_areas();
  tbb::parallel_for(0, K, [&](int k) {
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d y(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
      stats[current.vertex_labels(v)][k].add(w(v), X.row(v).transpose(), y);
    }
  });
  const auto residual = [&](const std::vector<detail::RigidStats>& s) {
    double r = 0.0;
    for (const auto& sk : s) r += detail::fit_rigid(sk).residual;
    return r;
  };
  std::vector<double> weight(S, 0.0);
  for (int v = 0; v < nv; ++v) weight[current.vertex_labels(v)] += w(v);
  for (;;) {
    std::map<LabelPair, double> border = border_lengths(mesh, label);
    for (const int e : kept_edges) {  // the pairs across a kept cut are not merged
      const auto [f0, f1] = mesh.edge_faces(e);
      if (f1 >= 0 && label[f0] != label[f1]) border.erase(ordered(label[f0], label[f1]));
    }
    double best_cost = tolerance;
    LabelPair best{-1, -1};
    std::vector<detail::RigidStats> best_stats;
    for (const auto& [pair, len] : border) {
      const auto [a, b] = pair;
      std::vector<detail::RigidStats> u = stats[a];
      for (int k = 0; k < K; ++k) u[k] += stats[b][k];
      const double wsum = (weight[a] + weight[b]) * K;
      if (!(wsum > 0.0)) continue;
      // The union's own RMS residual, not its increase over the parts': increases are
      // small at every step of a chain of merges and would add up until one segment is left.
      const double cost = std::sqrt(residual(u) / wsum);
      if (cost < best_cost && !bend_between(stats[a], stats[b]))
        best_cost = cost, best = pair, best_stats = std::move(u);
    }
    if (best.first < 0) break;
    const auto [a, b] = best;
    stats[a] = std::move(best_stats);
    weight[a] += weight[b];
    for (int& l : label)
      if (l == b) l = a;
  }
}

/// A boundary loop's joint: a label pair sharing part of the loop's length and the loop's
/// vertices between them, weighted by half their edge lengths. The pair sharing most of it is
/// the loop's joint (thesis figure 4.21, `major`); the others only join what it leaves apart.
struct JointCandidate {
  int loop;
  LabelPair segments;
  double length;
  std::vector<std::pair<int, double>> weights;  // vertex, weight
  bool major;
};

/// The joint candidates of loop i, the major one first; none (noted in unjointed_loops) when the
/// loop separates no two segments.
std::vector<JointCandidate> joints_of_loop(const Mesh& mesh, const VectorXi& face_labels,
                                            const VertexPath& loop, int i,
                                            std::vector<std::string>& unjointed_loops) {
  const auto& om = mesh.om();
  const int n = static_cast<int>(loop.size()), nv = mesh.num_vertices();
  std::map<LabelPair, double> share;
  std::map<LabelPair, std::map<int, double>> vertex_weight;
  for (int j = 0; j < n; ++j) {
    const int u = loop[j], v = loop[(j + 1) % n];
    if (u < 0 || u >= nv || v < 0 || v >= nv)
      throw InvalidInput("boundary loop " + std::to_string(i) + " has a vertex out of range");
    if (n < 3 && j == n - 1) break;  // a two-vertex "loop" has one edge
    const auto h = om.find_halfedge(om.vertex_handle(u), om.vertex_handle(v));
    // Last and first not neighbours: an open path (a motion cut ending on another boundary).
    if (j == n - 1 && !h.is_valid()) break;
    if (!h.is_valid())
      throw InvalidInput("boundary loop " + std::to_string(i) + ": vertices " +
                         std::to_string(u) + " and " + std::to_string(v) +
                         " are consecutive but not joined by an edge");
    const int e = om.edge_handle(h).idx();
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 < 0 || face_labels(f0) == face_labels(f1)) continue;
    const LabelPair pair = ordered(face_labels(f0), face_labels(f1));
    const double len = edge_length(mesh, e);
    share[pair] += len;
    vertex_weight[pair][u] += 0.5 * len;
    vertex_weight[pair][v] += 0.5 * len;
  }
  if (share.empty()) {
    unjointed_loops.push_back("boundary loop " + std::to_string(i) +
                       " separates no two segments: no joint");
    return {};
  }
  std::vector<JointCandidate> out;
  for (const auto& [pair, len] : share) {
    JointCandidate c{i, pair, len, {}, false};
    for (const auto& [v, wv] : vertex_weight[pair]) c.weights.emplace_back(v, wv);
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.length > b.length; });
  out.front().major = true;
  return out;
}

/// The maximum spanning forest of the segment graph under shared length (Kruskal) over the
/// loops' major candidates, then over the others, which only join segments the major ones left
/// in different trees (pdance: a loop around three segments whose major pair closed a cycle
/// left the head and neck a separate tree). Per segment, (other segment, candidate) of its
/// tree edges. A major candidate closing a cycle is dropped (noted when none of its loop's
/// candidates made a joint).
std::vector<std::vector<std::pair<int, int>>> spanning_forest(
    const std::vector<JointCandidate>& candidates, int S, std::vector<std::string>& unjointed_loops) {
  std::vector<int> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (candidates[a].major != candidates[b].major) return candidates[a].major;
    return candidates[a].length > candidates[b].length;
  });
  UnionFind sets(S);
  std::vector<std::vector<std::pair<int, int>>> adjacent(S);
  std::vector<int> cycle_closed;  // major candidates dropped
  std::map<int, bool> loop_jointed;
  for (const int c : order) {
    const auto [a, b] = candidates[c].segments;
    if (!sets.unite(a, b)) {
      if (candidates[c].major) cycle_closed.push_back(c);
      continue;
    }
    loop_jointed[candidates[c].loop] = true;
    adjacent[a].emplace_back(b, c);
    adjacent[b].emplace_back(a, c);
  }
  for (const int c : cycle_closed) {
    if (loop_jointed[candidates[c].loop]) continue;
    const auto [a, b] = candidates[c].segments;
    unjointed_loops.push_back("boundary loop " + std::to_string(candidates[c].loop) +
                              " between segments " + std::to_string(a) + " and " +
                              std::to_string(b) + " closes a cycle: no joint (loop broken)");
  }
  return adjacent;
}

/// The segments of one tree, breadth first from its first, each with the index in `order` of
/// the segment it was reached from (-1 for the first).
struct TreeOrder {
  std::vector<int> order, parent;
};

/// The tree holding `start`, its segments marked in `placed` (none of them marked before).
TreeOrder breadth_first(const std::vector<std::vector<std::pair<int, int>>>& adjacent, int start,
                        std::vector<bool>& placed) {
  TreeOrder tree{{start}, {-1}};
  placed[start] = true;
  for (std::size_t i = 0; i < tree.order.size(); ++i)
    for (const auto& [t, c] : adjacent[tree.order[i]])
      if (!placed[t]) {
        placed[t] = true;
        tree.order.push_back(t);
        tree.parent.push_back(static_cast<int>(i));
      }
  return tree;
}

/// The segment at the area centre of a tree: the one whose removal leaves the least area in any
/// one remaining piece (a weighted tree centroid), the larger on a tie. A torso among its limbs,
/// the middle of a chain: the root bone sits near the body's centre, not at one end of it.
int central_segment(const TreeOrder& tree, const VectorXd& area) {
  const std::vector<int>& order = tree.order;
  const std::vector<int>& parent = tree.parent;
  const int n = static_cast<int>(order.size());
  std::vector<double> below(n, 0.0), largest_child(n, 0.0);
  double total = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    below[i] += area(order[i]);
    total += area(order[i]);
    if (parent[i] >= 0) {
      below[parent[i]] += below[i];
      largest_child[parent[i]] = std::max(largest_child[parent[i]], below[i]);
    }
  }
  int best = 0;
  double best_piece = kInfinityArea;
  for (int i = 0; i < n; ++i) {
    const double piece = std::max(largest_child[i], total - below[i]);
    // Ties within a millionth of the area go to the larger segment (then the earlier one).
    const double tie = 1e-6 * total;
    if (piece < best_piece - tie ||
        (std::abs(piece - best_piece) <= tie && area(order[i]) > area(order[best]))) {
      best_piece = piece;
      best = i;
    }
  }
  return order[best];
}

/// A tree whose capped solid's volume is below this fraction of the diagonal cubed encloses
/// nothing (a sheet): its root stays the area centre.
constexpr double kMinTreeVolume = 1e-9;

/// The point of triangle (a, b, c) nearest p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d nearest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return a;  // a degenerate triangle
  return a + ab * (vb / sum) + ac * (vc / sum);
}

/// The root of a tree at its volume centre: its segments' solids' signed-tetrahedra centroid;
/// when that is inside (the tree's winding number there at least 0.5), the segment whose solid
/// winds most about it, else the segment of the tree's face nearest it, and that point. False
/// when the tree encloses no volume.
bool volume_centre_root(const Mesh& mesh, const VectorXi& face_labels,
                        const std::vector<std::vector<std::vector<int>>>& borders,
                        const std::vector<int>& tree, int& root, Eigen::Vector3d& head) {
  const Eigen::Vector3d o = mesh.positions().colwise().mean().transpose();
  std::vector<bool> in_tree(borders.size(), false);
  for (const int s : tree) in_tree[s] = true;
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  detail::for_each_solid_triangle(
      mesh, face_labels, borders,
      [&](int s, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
        if (!in_tree[s]) return;
        const Eigen::Vector3d p = a - o, q = b - o, r = c - o;
        const double v = p.dot(q.cross(r)) / 6.0;
        volume += v;
        first += v * (p + q + r) / 4.0;
      });
  const double diag = mesh.bbox_diagonal();
  if (!(std::abs(volume) > kMinTreeVolume * diag * diag * diag)) return false;
  const Eigen::Vector3d centre = o + first / volume;
  const double orientation = volume > 0.0 ? 1.0 : -1.0;  // faces inward: windings negative
  std::vector<double> winding(borders.size(), 0.0);
  detail::for_each_solid_triangle(
      mesh, face_labels, borders,
      [&](int s, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
        if (in_tree[s]) winding[s] += detail::solid_angle(a, b, c, centre) / detail::kFourPi;
      });
  double total = 0.0, best = -kInfinityArea;
  for (const int s : tree) {
    const double w = orientation * winding[s];
    total += w;
    if (w > best) best = w, root = s;
  }
  head = centre;
  if (total >= 0.5) return true;
  // Outside (a bent or hollow body): the tree's surface point nearest the centre.
  const MatrixX3i& F = mesh.faces();
  const MatrixX3d& X = mesh.positions();
  double nearest = kInfinityArea;
  for (int f = 0; f < F.rows(); ++f) {
    if (!in_tree[face_labels(f)]) continue;
    const Eigen::Vector3d q = nearest_on_triangle(centre, X.row(F(f, 0)).transpose(),
                                                  X.row(F(f, 1)).transpose(), X.row(F(f, 2)).transpose());
    if ((q - centre).squaredNorm() < nearest) {
      nearest = (q - centre).squaredNorm();
      head = q;
      root = face_labels(f);
    }
  }
  return true;
}

/// The forest rooted at each part's central segment, breadth first: fills the skeleton's
/// segment_parent, segment_joint, roots, num_joints and joint_segments. Returns the candidate of
/// each joint and the segments in BFS order.
std::pair<std::vector<int>, std::vector<int>> root_forest(
    const Mesh& mesh, const VectorXi& face_labels,
    const std::vector<std::vector<std::pair<int, int>>>& adjacent, const SkeletonOptions& options,
    KinematicSkeleton& out) {
  const int S = out.num_segments;
  out.segment_parent.setConstant(S, -1);
  out.segment_joint.setConstant(S, -1);
  std::vector<bool> seen(S, false);
  std::vector<int> joint_candidate, segment_order;
  std::vector<int> by_area(S);
  std::iota(by_area.begin(), by_area.end(), 0);
  std::stable_sort(by_area.begin(), by_area.end(),
                   [&](int a, int b) { return out.segment_area(a) > out.segment_area(b); });
  std::vector<bool> placed(S, false);
  const std::vector<std::vector<std::vector<int>>> borders =
      detail::border_cycles(mesh, face_labels, S);
  std::vector<Eigen::Vector3d> heads;
  for (const int largest : by_area) {
    if (placed[largest]) continue;
    const TreeOrder tree = breadth_first(adjacent, largest, placed);
    int root = central_segment(tree, out.segment_area);
    // NaN: the root's node (filled in once the nodes are placed).
    Eigen::Vector3d head = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    int centre_root = root;
    volume_centre_root(mesh, face_labels, borders, tree.order, centre_root, head);
    if (options.root_at_volume_centre) root = centre_root;
    heads.push_back(head);
    out.roots.push_back(root);
    std::queue<int> queue;
    queue.push(root);
    seen[root] = true;
    while (!queue.empty()) {
      const int s = queue.front();
      queue.pop();
      segment_order.push_back(s);
      for (const auto& [t, c] : adjacent[s]) {
        if (seen[t]) continue;
        seen[t] = true;
        out.segment_parent(t) = s;
        out.segment_joint(t) = static_cast<int>(joint_candidate.size());
        joint_candidate.push_back(c);
        queue.push(t);
      }
    }
  }
  out.volume_centres.resize(static_cast<Eigen::Index>(heads.size()), 3);
  for (std::size_t r = 0; r < heads.size(); ++r) out.volume_centres.row(r) = heads[r].transpose();
  const int J = static_cast<int>(joint_candidate.size());
  out.num_joints = J;
  out.joint_segments.resize(J, 2);
  for (int s = 0; s < S; ++s)
    if (out.segment_joint(s) >= 0) {
      out.joint_segments(out.segment_joint(s), 0) = out.segment_parent(s);
      out.joint_segments(out.segment_joint(s), 1) = s;
    }
  return {std::move(joint_candidate), std::move(segment_order)};
}

using PointWeights = std::vector<std::vector<std::pair<int, double>>>;

/// The weighted mean of a point's vertices at `position(v)`; the plain mean without weight (a
/// zero-area segment).
template <class Position>
Eigen::RowVector3d weighted_point(const std::vector<std::pair<int, double>>& weights,
                                  const Position& position) {
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  double wsum = 0.0;
  for (const auto& [v, wv] : weights) {
    sum += wv * position(v);
    wsum += wv;
  }
  if (wsum > 0.0) return Eigen::RowVector3d(sum / wsum);
  sum.setZero();
  for (const auto& [v, wv] : weights) sum += position(v);
  return Eigen::RowVector3d(sum / std::max<std::size_t>(1, weights.size()));
}

/// C and C_frames from the point weights (rows 0..J-1 joints, then nodes).
void place_points(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                  const PointWeights& point_weights, KinematicSkeleton& out) {
  const int P = static_cast<int>(point_weights.size());
  out.C.resize(P, 3);
  for (int p = 0; p < P; ++p)
    out.C.row(p) =
        weighted_point(point_weights[p], [&](int v) { return mesh.positions().row(v); });
  const int K = static_cast<int>(frames.rows());
  out.C_frames.resize(K, 3 * P);
  tbb::parallel_for(0, K, [&](int k) {
    for (int p = 0; p < P; ++p) {
      const Eigen::RowVector3d c = weighted_point(point_weights[p], [&](int v) {
        return Eigen::RowVector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
      });
      for (int d = 0; d < 3; ++d) out.C_frames(k, 3 * p + d) = c(d);
    }
  });
}

/// Per segment, its inner vertices (all of whose faces are in it: a boundary vertex moves with
/// either side); all its vertices when it has fewer than 3 inner ones.
std::vector<std::vector<int>> inner_vertices(const Mesh& mesh, const VectorXi& face_labels, int S) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const MatrixX3i& F = mesh.faces();
  std::vector<int> only(nv, -1);  // the vertex's one segment, -2 for several, -1 none
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      int& o = only[F(f, c)];
      o = o == -1 || o == face_labels(f) ? face_labels(f) : -2;
    }
  std::vector<std::vector<int>> members(S);
  for (int v = 0; v < nv; ++v)
    if (only[v] >= 0) members[only[v]].push_back(v);
  for (int f = 0; f < nf; ++f)
    if (members[face_labels(f)].size() < 3)
      for (int c = 0; c < 3; ++c) members[face_labels(f)].push_back(F(f, c));
  return members;
}

/// Per frame, the rigid fit of `vertices` weighted by area times a Gaussian of their distance
/// to `centre` (standard deviation sigma; 0 = no falloff).
std::vector<detail::RigidFit> local_fits(const Mesh& mesh,
                                         const Eigen::Ref<const FrameMatrix>& frames,
                                         const std::vector<int>& vertices,
                                         const Eigen::Vector3d& centre, double sigma,
                                         double& weight) {
  const int K = static_cast<int>(frames.rows());
  const MatrixX3d& X = mesh.positions();
  const VectorXd& area = mesh.vertex_areas();
  std::vector<double> w(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const double d2 = (X.row(vertices[i]).transpose() - centre).squaredNorm();
    const double falloff = sigma > 0.0 ? std::exp(-0.5 * d2 / (sigma * sigma)) : 1.0;
    w[i] = (area(vertices[i]) + 1e-300) * falloff;
  }
  weight = 0.0;
  for (const double x : w) weight += x;
  std::vector<detail::RigidFit> fits(K);
  tbb::parallel_for(0, K, [&](int k) {
    detail::RigidStats st;
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const int v = vertices[i];
      st.add(w[i], X.row(v).transpose(),
             Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2)));
    }
    fits[k] = detail::fit_rigid(st);
  });
  return fits;
}

/// Moves each joint from its boundary's centroid b to where its two segments' rigid motions
/// move apart least over the frames (the centre their relative motion turns about):
/// min_x sum_k |(R_kc - R_kp) x + t_kc - t_kp|^2 + lambda |x - b|^2 (lambda: kJointMisfitPrior),
/// at most kMaxJointCentreShift from b and kept inside the mesh (back towards b). The motions
/// are fitted near the joint (kJointFitRadius): a torso that bends elsewhere, or a limb with a
/// second joint further out, would move the centre. In frame k the joint is the mean of where
/// the two motions take it. A boundary drawn by the geometry (a crease below a shoulder, a cut
/// across a torso) is seldom where the part turns.
void place_joints_at_rotation_centres(const Mesh& mesh,
                                      const Eigen::Ref<const FrameMatrix>& frames,
                                      const VectorXi& face_labels,
                                      const std::vector<VertexPath>& joint_vertices,
                                      KinematicSkeleton& out) {
  const int J = out.num_joints, S = out.num_segments, K = static_cast<int>(frames.rows());
  if (J == 0 || K < 2) return;
  const auto members = inner_vertices(mesh, face_labels, S);
  const double diag = mesh.bbox_diagonal();
  // The inside tests of the bisections below.
  const std::shared_ptr<const WindingNumberTree> shared_solid = shared_winding_number_tree(mesh);
  const WindingNumberTree& solid = *shared_solid;
  for (int j = 0; j < J; ++j) {
    const int p = out.joint_segments(j, 0), c = out.joint_segments(j, 1);
    const Eigen::Vector3d b = out.C.row(j).transpose();
    double radius = 0.0;
    for (const int v : joint_vertices[j])
      radius += (mesh.positions().row(v).transpose() - b).norm();
    radius /= static_cast<double>(std::max<std::size_t>(1, joint_vertices[j].size()));
    if (!(radius > 0.0)) continue;
    double wp = 0.0, wc = 0.0;
    const auto fp = local_fits(mesh, frames, members[p], b, kJointFitRadius * radius, wp);
    const auto fc = local_fits(mesh, frames, members[c], b, kJointFitRadius * radius, wc);
    if (!(wp > 0.0) || !(wc > 0.0)) continue;
    double misfit = 0.0;  // mean over the frames of both fits' squared RMS residuals
    for (int k = 0; k < K; ++k) misfit += (fp[k].residual / wp + fc[k].residual / wc) / K;
    const double prior = kJointMisfitPrior * misfit / (radius * radius) + kJointPriorFloor;
    Eigen::Matrix3d A = prior * Eigen::Matrix3d::Identity();
    Eigen::Vector3d rhs = prior * b;
    for (int k = 0; k < K; ++k) {
      const Eigen::Matrix3d D = fc[k].R - fp[k].R;
      A += D.transpose() * D;
      rhs -= D.transpose() * (fc[k].t - fp[k].t);
    }
    Eigen::Vector3d x = A.ldlt().solve(rhs);
    if (!x.allFinite()) continue;
    if ((x - b).norm() > kMaxJointCentreShift * diag)
      x = b + kMaxJointCentreShift * diag * (x - b).normalized();
    if (!solid.inside(x)) {
      if (!solid.inside(b)) continue;  // an open cut's centroid on the surface: left there
      double lo = 0.0, hi = 1.0;
      for (int i = 0; i < kJointBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        (solid.inside(b + mid * (x - b)) ? lo : hi) = mid;
      }
      x = b + lo * (x - b);
    }
    out.C.row(j) = x.transpose();
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d y = 0.5 * (fp[k].R * x + fp[k].t + fc[k].R * x + fc[k].t);
      for (int d = 0; d < 3; ++d) out.C_frames(k, 3 * j + d) = y(d);
    }
  }
}

/// Bones (node p -> joint j), (joint j -> node c), in BFS order of the child segments.
void make_bones(const std::vector<int>& segment_order, KinematicSkeleton& out) {
  const int J = out.num_joints, S = out.num_segments;
  std::vector<std::array<int, 2>> bones;
  std::vector<int> parents;
  std::vector<int> bone_into_node(S, -1);  // bone ending at node s
  for (const int s : segment_order) {
    const int j = out.segment_joint(s);
    if (j < 0) continue;
    const int p = out.segment_parent(s);
    bones.push_back({J + p, j});
    parents.push_back(bone_into_node[p]);
    bones.push_back({j, J + s});
    parents.push_back(static_cast<int>(bones.size()) - 2);
    bone_into_node[s] = static_cast<int>(bones.size()) - 1;
  }
  out.BE.resize(static_cast<Eigen::Index>(bones.size()), 2);
  out.P.resize(static_cast<Eigen::Index>(bones.size()));
  for (std::size_t b = 0; b < bones.size(); ++b) {
    out.BE(b, 0) = bones[b][0];
    out.BE(b, 1) = bones[b][1];
    out.P(b) = parents[b];
  }
}

}  // namespace

Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options) {
  return merge_segments(reference, frames, face_labels, options, {});
}

Labels merge_segments(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                      const VectorXi& face_labels, const SegmentMergeOptions& options,
                      const std::vector<int>& kept_edges) {
  for (const int e : kept_edges)
    if (e < 0 || e >= reference.num_edges())
      throw InvalidInput("kept edge " + std::to_string(e) + " is out of range");
  detail::check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  if (!(options.rigid_tolerance >= 0.0) || !std::isfinite(options.rigid_tolerance))
    throw InvalidInput("rigid_tolerance must be >= 0");
  std::vector<int> label(face_labels.data(), face_labels.data() + reference.num_faces());
  merge_slivers(reference, label);
  if (options.rigid_tolerance > 0.0 && frames.rows() > 1)
    merge_rigid_neighbours(reference, frames, options.rigid_tolerance * reference.bbox_diagonal(),
                           kept_edges, label);
  return detail::renumbered(reference, label);
}

KinematicSkeleton kinematic_skeleton(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const std::vector<VertexPath>& boundary_loops,
                                     const SkeletonOptions& options) {
  detail::check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  const int nf = reference.num_faces();
  const int S = nf ? face_labels.maxCoeff() + 1 : 0;
  KinematicSkeleton out;
  out.num_segments = S;
  out.segment_area.setZero(S);
  const VectorXd area = input_face_areas(reference);
  for (int f = 0; f < nf; ++f) out.segment_area(face_labels(f)) += area(f);
  for (int s = 0; s < S; ++s)
    if (!(out.segment_area(s) > 0.0) &&
        std::find(face_labels.data(), face_labels.data() + nf, s) == face_labels.data() + nf)
      throw InvalidInput("face_labels skips label " + std::to_string(s) +
                         " (labels must be 0..S-1, each used)");

  std::vector<JointCandidate> candidates;
  for (std::size_t i = 0; i < boundary_loops.size(); ++i)
    for (auto& c : joints_of_loop(reference, face_labels, boundary_loops[i],
                                  static_cast<int>(i), out.unjointed_loops))
      candidates.push_back(std::move(c));
  const auto adjacent = spanning_forest(candidates, S, out.unjointed_loops);
  const auto [joint_candidate, segment_order] =
      root_forest(reference, face_labels, adjacent, options, out);
  const int J = out.num_joints;

  // Point weights: joints from their boundary vertices, nodes from the area of their faces.
  PointWeights point_weights(J + S);
  for (int j = 0; j < J; ++j) {
    point_weights[j] = candidates[joint_candidate[j]].weights;
    VertexPath vertices;
    for (const auto& [v, wv] : point_weights[j]) vertices.push_back(v);
    out.joint_vertices.push_back(std::move(vertices));
  }
  std::vector<std::map<int, double>> node(S);
  const MatrixX3i& F = reference.faces();
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) node[face_labels(f)][F(f, k)] += area(f) / 3.0;
  for (int s = 0; s < S; ++s) point_weights[J + s].assign(node[s].begin(), node[s].end());
  place_points(reference, frames, point_weights, out);
  for (Eigen::Index r = 0; r < out.volume_centres.rows(); ++r)  // a tree of no volume: its node
    if (!out.volume_centres.row(r).allFinite())
      out.volume_centres.row(r) = out.C.row(J + out.roots[r]);
  if (options.root_at_volume_centre) out.root_heads = out.volume_centres;
  place_joints_at_rotation_centres(reference, frames, face_labels, out.joint_vertices, out);
  make_bones(segment_order, out);
  return out;
}

}  // namespace meshseg
