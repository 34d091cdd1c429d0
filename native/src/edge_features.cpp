#include "meshseg/edge_features.h"

#include "meshseg/errors.h"
#include "stopwatch.h"
#include "surface_ball.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace meshseg {
namespace {

using detail::Clock;
using detail::seconds_since;

/// Curvedness (unit-scale mesh) below which a vertex counts as flat for the shape index: real
/// curvatures of a unit-size mesh are >= 1e-3, round-off on flat faces is ~1e-13.
constexpr double kFlatCurvedness = 1e-8;

enum CriterionColumn {
  kK1, kK2, kGaussian, kMean, kShapeIndex, kCurvedness, kGlobalCurvature, kShapeDiameter
};

/// The vertex of face f that is neither a nor b.
int third_vertex(const MatrixX3i& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return F(f, 0);  // unreachable on a validated mesh
}

/// Mean of each criterion over the neighbours of v other than a and b (thesis figure 4.3b);
/// v's own values when it has no other neighbour (a valence-2 vertex).
Eigen::Matrix<double, kNumCriteria, 1> ring_mean(const Mesh& mesh, const MatrixXdRow& criteria,
                                                 int v, int a, int b) {
  Eigen::Matrix<double, kNumCriteria, 1> sum = Eigen::Matrix<double, kNumCriteria, 1>::Zero();
  int count = 0;
  const auto& offsets = mesh.adjacency_offsets();
  const auto& targets = mesh.adjacency_targets();
  for (int i = offsets[v]; i < offsets[v + 1]; ++i) {
    const int w = targets[i];
    if (w == a || w == b) continue;
    sum += criteria.row(w).transpose();
    ++count;
  }
  if (count == 0) return criteria.row(v).transpose();
  return sum / count;
}

}  // namespace

const std::vector<std::string>& criterion_names() {
  static const std::vector<std::string> names = {
      "k1", "k2", "gaussian", "mean", "shape_index", "curvedness", "global_curvature",
      "shape_diameter"};
  return names;
}

const std::vector<std::string>& edge_feature_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const char* scope : {"side", "ring"})
      for (const auto& criterion : criterion_names()) {
        out.push_back(criterion + "_" + scope + "_sum");
        out.push_back(criterion + "_" + scope + "_absdiff");
      }
    out.push_back("dihedral_angle");
    return out;
  }();
  return names;
}

double signed_dihedral_angle(const Mesh& mesh, int edge) {
  const auto [f0, f1] = mesh.edge_faces(edge);
  if (f1 < 0) return 0.0;
  const Eigen::Vector3d n0 = mesh.face_normals().row(f0), n1 = mesh.face_normals().row(f1);
  const double angle = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
  // Convex when the far vertex of the second face lies below the plane of the first.
  const int a = mesh.edges()(edge, 0), b = mesh.edges()(edge, 1);
  const int d = third_vertex(mesh.faces(), f1, a, b);
  const Eigen::Vector3d pa = mesh.normalized_positions().row(a),
                        pd = mesh.normalized_positions().row(d);
  return n0.dot(pd - pa) <= 0.0 ? angle : -angle;
}

namespace {

/// The six curvature criteria (columns kK1..kCurvedness of C, #V by 8) from k1 and k2.
void curvature_criteria(const VectorXd& k1s, const VectorXd& k2s, MatrixXdRow& C) {
  const int nv = static_cast<int>(k1s.size());
  C.resize(nv, kNumCriteria);
  for (int v = 0; v < nv; ++v) {
    const double k1 = k1s(v), k2 = k2s(v);
    C(v, kK1) = k1;
    C(v, kK2) = k2;
    C(v, kGaussian) = k1 * k2;
    C(v, kMean) = 0.5 * (k1 + k2);
    C(v, kCurvedness) = std::sqrt(0.5 * (k1 * k1 + k2 * k2));
    // atan2 equals atan((k1+k2)/(k1-k2)) for k1 > k2 and gives +-1 on umbilics. Where the
    // surface is flat the ratio is 0/0 and round-off would pick any value: call it 0.
    C(v, kShapeIndex) = C(v, kCurvedness) > kFlatCurvedness
                            ? (2.0 / M_PI) * std::atan2(k1 + k2, k1 - k2)
                            : 0.0;
  }
}

/// The pose-invariant criteria (global curvature, shape diameter) of a posed frame: the
/// reference's.
void copy_pose_invariant_criteria(const MatrixXdRow& reference, MatrixXdRow& C) {
  C.col(kGlobalCurvature) = reference.col(kGlobalCurvature);
  C.col(kShapeDiameter) = reference.col(kShapeDiameter);
}

/// The 8 criteria per vertex, the pose-invariant columns copied from `reference` when given.
MatrixXdRow compute_vertex_criteria(const Mesh& mesh, const FeatureOptions& options,
                                    const MatrixXdRow* reference,
                                    std::vector<std::pair<std::string, double>>& seconds,
                                    Progress* progress = nullptr) {
  // The shape diameter does not depend on the curvature: with nobody watching the progress, it
  // runs alongside the curvature and global curvature, whose serial parts (the centre net, the
  // sample grouping) would leave a core idle. (A progress has one stage at a time, so a watched
  // call runs them one after the other.) Each is deterministic, so the values are the same;
  // their seconds then overlap.
  const bool alongside = reference == nullptr && progress == nullptr;
  VectorXd sdf;
  double sdf_seconds = 0.0;
  tbb::task_group group;
  if (alongside)
    group.run([&] {
      const auto t = Clock::now();
      sdf = shape_diameter(mesh, options.shape_diameter).vertex_normalized;
      sdf_seconds = seconds_since(t);
    });
  MatrixXdRow C;
  try {
    begin_stage(progress, "curvature", 1);
    check_cancelled(progress);
    auto start = Clock::now();
    // k1 and k2 only: the criteria do not use the directions.
    const PrincipalCurvatures curvature = principal_curvature_values(mesh, options.curvature);
    seconds.emplace_back("curvature", seconds_since(start));
    advance_stage(progress);

    curvature_criteria(curvature.k1, curvature.k2, C);
    if (reference) {
      copy_pose_invariant_criteria(*reference, C);
    } else {
      start = Clock::now();
      const VectorXd mean = C.col(kMean);
      C.col(kGlobalCurvature) = global_curvature(mesh, mean, options.global_curvature, progress);
      seconds.emplace_back("global_curvature", seconds_since(start));
    }
  } catch (...) {
    group.cancel();
    group.wait();
    throw;
  }
  group.wait();  // rethrows what the shape diameter threw
  if (alongside) {
    C.col(kShapeDiameter) = sdf;
    seconds.emplace_back("shape_diameter", sdf_seconds);
  } else if (!reference) {
    const auto start = Clock::now();
    C.col(kShapeDiameter) =
        shape_diameter(mesh, options.shape_diameter, progress).vertex_normalized;
    seconds.emplace_back("shape_diameter", seconds_since(start));
  }
  return C;
}

/// Edges per block of boundary_function() (1 MB of features: stays in cache).
constexpr int kAssemblyBlock = 4096;

/// The edges sorted by the spatial rank (Mesh::spatial_vertex_order) of their lower-ranked
/// end, ties by edge index: a counting sort, linear in #E.
std::vector<int> spatial_edge_order(const Mesh& mesh) {
  const int nv = mesh.num_vertices(), ne = mesh.num_edges();
  const MatrixX2i& E = mesh.edges();
  std::vector<int> rank(nv);
  const std::vector<int>& vertex_order = mesh.spatial_vertex_order();
  for (int i = 0; i < nv; ++i) rank[vertex_order[i]] = i;
  std::vector<int> start(nv + 1, 0);
  for (int e = 0; e < ne; ++e) ++start[std::min(rank[E(e, 0)], rank[E(e, 1)]) + 1];
  for (int i = 0; i < nv; ++i) start[i + 1] += start[i];
  std::vector<int> order(ne);
  for (int e = 0; e < ne; ++e) order[start[std::min(rank[E(e, 0)], rank[E(e, 1)])]++] = e;
  return order;
}

/// Length of the segment [p, q] inside the ball of radius r around m.
double clipped_length(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& m,
                      double r) {
  const Eigen::Vector3d d = q - p;
  const double A = d.squaredNorm();
  if (!(A > 0.0)) return 0.0;
  // The foot of m on the line, computed directly (not from |p - m|^2 - B^2 / A, which cancels
  // when r is small against |p - m|).
  const double foot_t = (m - p).dot(d) / A;
  const double h2 = (p + foot_t * d - m).squaredNorm();
  if (h2 >= r * r) return 0.0;
  const double half = std::sqrt((r * r - h2) / A);
  const double t0 = std::max(0.0, foot_t - half), t1 = std::min(1.0, foot_t + half);
  return t1 > t0 ? (t1 - t0) * std::sqrt(A) : 0.0;
}

/// The vertex nearest `target` found by walking from `start` to the neighbour nearest the
/// target while that gets nearer, never onto the edge's ends a and b (the side centres lie
/// within a few edges of c and d).
int walk_towards(const Mesh& mesh, const MatrixX3d& P, int start, const Eigen::Vector3d& target,
                 int a, int b) {
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  int v = start;
  double best = (P.row(v).transpose() - target).squaredNorm();
  for (int step = 0; step < 256; ++step) {
    int next = -1;
    for (int i = offsets[v]; i < offsets[v + 1]; ++i) {
      if (targets[i] == a || targets[i] == b) continue;
      const double d2 = (P.row(targets[i]).transpose() - target).squaredNorm();
      if (d2 < best) {
        best = d2;
        next = targets[i];
      }
    }
    if (next < 0) break;
    v = next;
  }
  return v;
}

/// The edge features of edge_features.h's "edge_radius" paragraph for every edge. The disc
/// means are made once per vertex (a disc around every vertex, not two per edge: 8 times less
/// work) and read at the vertex nearest each side centre.
void assemble_surface_edge_features(const Mesh& mesh, const MatrixXdRow& C, double radius,
                                    const std::vector<int>& order, MatrixXdRow& features,
                                    Progress* progress) {
  const MatrixX3i& F = mesh.faces();
  const MatrixX2i& E = mesh.edges();
  const MatrixX3d& P = mesh.normalized_positions();
  const VectorXd& area = mesh.vertex_areas();
  const int nv = mesh.num_vertices(), ne = mesh.num_edges();
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  const std::vector<int>& vertex_order = mesh.spatial_vertex_order();
  // The signed dihedral angle of every edge and the edge of every adjacency slot.
  std::vector<double> angle(ne);
  std::vector<int> slot_edge(targets.size(), -1);
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, 4096), [&](const tbb::blocked_range<int>& r) {
    for (int e = r.begin(); e != r.end(); ++e) angle[e] = signed_dihedral_angle(mesh, e);
  });
  for (int e = 0; e < ne; ++e)
    for (const auto& [v, w] : {std::pair{E(e, 0), E(e, 1)}, std::pair{E(e, 1), E(e, 0)}})
      for (int i = offsets[v]; i < offsets[v + 1]; ++i)
        if (targets[i] == w) slot_edge[i] = e;
  tbb::enumerable_thread_specific<detail::BallScratch> scratch_per_thread(
      [nv] { return detail::BallScratch(nv); });
  using Criteria = Eigen::Matrix<double, kNumCriteria, 1>;
  const double r2 = radius * radius, side_r2 = 0.25 * r2;
  // Per vertex: the area-weighted mean over the vertices within r / 2 (side disc) and within r
  // (ring disc, the vertex itself left out), and whether the ring disc reaches past the
  // vertex's own ring (when not, the edge takes the thesis ring, which leaves a and b out).
  MatrixXdRow side_disc(nv, kNumCriteria), ring_disc(nv, kNumCriteria);
  std::vector<char> ring_beyond(nv, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 512), [&](const tbb::blocked_range<int>& r) {
    detail::BallScratch& ball = scratch_per_thread.local();
    for (int i = r.begin(); i != r.end(); ++i) {
      const int v = vertex_order[i];
      const Eigen::Vector3d pv = P.row(v).transpose();
      detail::collect_ball(mesh, P, {v}, pv, radius, 0, ball);
      Criteria side_sum = Criteria::Zero(), ring_sum = Criteria::Zero();
      double side_w = 0.0, ring_w = 0.0;
      int near_neighbours = 0;  // the neighbours of v within r (the search's first ring)
      for (int k = offsets[v]; k < offsets[v + 1]; ++k)
        near_neighbours += (P.row(targets[k]).transpose() - pv).squaredNorm() <= r2;
      for (const int w : ball.queue) {
        const double weight = area(w);
        const Criteria value = C.row(w).transpose();
        if ((P.row(w).transpose() - pv).squaredNorm() <= side_r2) {
          side_sum += weight * value;
          side_w += weight;
        }
        if (w != v) {
          ring_sum += weight * value;
          ring_w += weight;
        }
      }
      const Criteria own = C.row(v).transpose();
      side_disc.row(v) = (side_w > 0.0 ? Criteria(side_sum / side_w) : own).transpose();
      ring_disc.row(v) = (ring_w > 0.0 ? Criteria(ring_sum / ring_w) : own).transpose();
      ring_beyond[v] = ball.queue.size() > static_cast<std::size_t>(1 + near_neighbours);
    }
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, 1024), [&](const tbb::blocked_range<int>& r) {
    detail::BallScratch& ball = scratch_per_thread.local();
    for (int i = r.begin(); i != r.end(); ++i) {
      const int e = order[i];
      const int a = E(e, 0), b = E(e, 1);
      const auto [f0, f1] = mesh.edge_faces(e);
      const int c = third_vertex(F, f0, a, b);
      const int d = f1 >= 0 ? third_vertex(F, f1, a, b) : c;
      const Eigen::Vector3d pa = P.row(a).transpose(), pb = P.row(b).transpose();
      const Eigen::Vector3d m = 0.5 * (pa + pb);
      Eigen::Vector3d n = mesh.face_normals().row(f0).transpose();
      if (f1 >= 0) n += mesh.face_normals().row(f1).transpose();
      Eigen::Vector3d side = n.cross(pb - pa);
      if (side.dot(P.row(c).transpose() - m) < 0.0) side = -side;
      const double side_norm = side.norm();
      if (side_norm > 0.0) side /= side_norm;
      // Angle crossed per unit length: the edges at the vertices within r of m.
      detail::collect_ball(mesh, P, {a, b}, m, radius, 0, ball);
      const int stamp = ball.current;
      double crossed = 0.0;
      for (const int w : ball.queue) {
        const Eigen::Vector3d pw = P.row(w).transpose();
        for (int k = offsets[w]; k < offsets[w + 1]; ++k) {
          const int x = targets[k];
          if (ball.stamp[x] == stamp && x < w) continue;  // counted from x
          crossed += angle[slot_edge[k]] * clipped_length(pw, P.row(x).transpose(), m, radius);
        }
      }
      // The side and ring discs at the vertex nearest each side centre m +- r side.
      Criteria side_mean[2], ring_mean_of[2];
      const int own[2] = {c, d};
      for (int s = 0; s < (f1 >= 0 ? 2 : 1); ++s) {
        const Eigen::Vector3d centre = m + (s == 0 ? radius : -radius) * side;
        const int q = walk_towards(mesh, P, own[s], centre, a, b);
        const bool at_own = q == own[s];
        side_mean[s] = side_disc.row(q).transpose();
        ring_mean_of[s] = at_own && !ring_beyond[q] ? ring_mean(mesh, C, q, a, b)
                                                    : Criteria(ring_disc.row(q).transpose());
      }
      if (f1 < 0) {  // one side only: both sides are c's (as the thesis features)
        side_mean[1] = side_mean[0];
        ring_mean_of[1] = ring_mean_of[0];
      }
      for (int k = 0; k < kNumCriteria; ++k) {
        features(e, 2 * k) = side_mean[0](k) + side_mean[1](k);
        features(e, 2 * k + 1) = std::abs(side_mean[0](k) - side_mean[1](k));
        features(e, 2 * kNumCriteria + 2 * k) = ring_mean_of[0](k) + ring_mean_of[1](k);
        features(e, 2 * kNumCriteria + 2 * k + 1) =
            std::abs(ring_mean_of[0](k) - ring_mean_of[1](k));
      }
      features(e, kNumEdgeFeatures - 1) = crossed / (2.0 * radius);
    }
    advance_stage(progress, r.size());
  });
}

void validate_reference(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                        const FeatureOptions& options) {
  if (options.edge_radius != 0.0)
    throw InvalidInput("edge_radius > 0 is not supported for posed frames (animated meshes use "
                       "the thesis' one-ring edge features); got " +
                       std::to_string(options.edge_radius));
  if (reference_criteria.rows() != mesh.num_vertices() || reference_criteria.cols() != kNumCriteria)
    throw InvalidInput("reference_criteria must be #V by " + std::to_string(kNumCriteria) + " (" +
                       std::to_string(mesh.num_vertices()) + " by " +
                       std::to_string(kNumCriteria) + "), got " +
                       std::to_string(reference_criteria.rows()) + " by " +
                       std::to_string(reference_criteria.cols()));
}

/// edge_features(), with the pose-invariant columns copied from `reference` when it is given.
EdgeFeatures compute_edge_features(const Mesh& mesh, const FeatureOptions& options,
                                   const MatrixXdRow* reference, Progress* progress = nullptr) {
  if (!(options.edge_radius >= 0.0) || !std::isfinite(options.edge_radius))
    throw InvalidInput("edge_features: edge_radius must be finite and >= 0, got " +
                       std::to_string(options.edge_radius));
  EdgeFeatures out;
  out.vertex_criteria = compute_vertex_criteria(mesh, options, reference, out.seconds, progress);
  begin_stage(progress, "edge_assembly", mesh.num_edges());
  const auto start = Clock::now();
  out.edges = mesh.edges();
  out.features.resize(mesh.num_edges(), kNumEdgeFeatures);
  // Edges visited along the vertices' spatial order (a block reads nearby criteria rows and
  // OpenMesh records); each edge's row is written where it belongs.
  const std::vector<int> order = spatial_edge_order(mesh);
  if (options.edge_radius > 0.0) {
    assemble_surface_edge_features(mesh, out.vertex_criteria, options.edge_radius, order,
                                   out.features, progress);
    out.seconds.emplace_back("edge_assembly", seconds_since(start));
    return out;
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, mesh.num_edges(), 4096),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int i = r.begin(); i != r.end(); ++i) {
                        const int e = order[i];
                        assemble_edge_features(mesh, out.vertex_criteria, e, e + 1,
                                               out.features.middleRows(e, 1));
                      }
                      advance_stage(progress, r.size());
                    });
  out.seconds.emplace_back("edge_assembly", seconds_since(start));
  return out;
}

}  // namespace

void assemble_edge_features(const Mesh& mesh, const MatrixXdRow& C, int begin, int end,
                            Eigen::Ref<MatrixXdRow> features) {
  const MatrixX3i& F = mesh.faces();
  const MatrixX2i& E = mesh.edges();
  for (int e = begin; e != end; ++e) {
    const int row = e - begin;
    const int a = E(e, 0), b = E(e, 1);
    const auto [f0, f1] = mesh.edge_faces(e);
    const int c = third_vertex(F, f0, a, b);
    const int d = f1 >= 0 ? third_vertex(F, f1, a, b) : c;
    const Eigen::Matrix<double, kNumCriteria, 1> side_c = C.row(c).transpose(),
                                                 side_d = C.row(d).transpose();
    const auto ring_c = ring_mean(mesh, C, c, a, b);
    const auto ring_d = f1 >= 0 ? ring_mean(mesh, C, d, a, b) : ring_c;
    for (int k = 0; k < kNumCriteria; ++k) {
      features(row, 2 * k) = side_c(k) + side_d(k);
      features(row, 2 * k + 1) = std::abs(side_c(k) - side_d(k));
      features(row, 2 * kNumCriteria + 2 * k) = ring_c(k) + ring_d(k);
      features(row, 2 * kNumCriteria + 2 * k + 1) = std::abs(ring_c(k) - ring_d(k));
    }
    features(row, kNumEdgeFeatures - 1) = signed_dihedral_angle(mesh, e);
  }
}

MatrixXdRow vertex_criteria_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                                  const FeatureOptions& options) {
  CurvatureWorkspace workspace;
  MatrixXdRow C;
  vertex_criteria_posed(mesh, reference_criteria, options, workspace, C);
  return C;
}

void vertex_criteria_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                           const FeatureOptions& options, CurvatureWorkspace& workspace,
                           MatrixXdRow& C) {
  validate_reference(mesh, reference_criteria, options);
  const PrincipalCurvatures& curvature =
      principal_curvature_values(mesh, options.curvature, workspace);
  curvature_criteria(curvature.k1, curvature.k2, C);
  copy_pose_invariant_criteria(reference_criteria, C);
}

EdgeFeatures edge_features(const Mesh& mesh, const FeatureOptions& options, Progress* progress) {
  return compute_edge_features(mesh, options, nullptr, progress);
}

BoundaryFunction boundary_function(const Mesh& mesh, const BoostedStumps& model,
                                   const FeatureOptions& options, Progress* progress) {
  BoundaryFunction out;
  if (options.edge_radius != 0.0 || mesh.num_edges() == 0) {
    // The surface-scope assembly works on every edge at once (it shares disc means).
    EdgeFeatures features = compute_edge_features(mesh, options, nullptr, progress);
    out.H = evaluate(model, features.features);
    out.edges = std::move(features.edges);
    out.vertex_criteria = std::move(features.vertex_criteria);
    out.seconds = std::move(features.seconds);
    return out;
  }
  if (model.num_features != kNumEdgeFeatures)
    throw InvalidInput("X has " + std::to_string(kNumEdgeFeatures) +
                       " feature columns but the model expects " +
                       std::to_string(model.num_features));
  out.vertex_criteria = compute_vertex_criteria(mesh, options, nullptr, out.seconds, progress);
  begin_stage(progress, "edge_assembly", mesh.num_edges());
  const auto start = Clock::now();
  out.edges = mesh.edges();
  const int ne = mesh.num_edges();
  out.H.resize(ne);
  const std::vector<int> order = spatial_edge_order(mesh);
  // Edges in the spatial order, as edge_features(); per edge its row of a block, then H of the
  // block's rows (evaluate is row by row: the same value as over the whole matrix).
  tbb::enumerable_thread_specific<MatrixXdRow> blocks(
      [] { return MatrixXdRow(kAssemblyBlock, kNumEdgeFeatures); });
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, kAssemblyBlock), [&](const tbb::blocked_range<int>& r) {
    MatrixXdRow& block = blocks.local();
    const int n = static_cast<int>(r.size());
    if (block.rows() < n) block.resize(n, kNumEdgeFeatures);  // a guard: chunks fit the block
    for (int i = 0; i < n; ++i) {
      const int e = order[r.begin() + i];
      assemble_edge_features(mesh, out.vertex_criteria, e, e + 1, block.middleRows(i, 1));
    }
    if (!block.topRows(n).allFinite())
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < kNumEdgeFeatures; ++j)
          if (!std::isfinite(block(i, j)))  // evaluate()'s message, with the edge's own row
            throw InvalidInput("X(" + std::to_string(order[r.begin() + i]) + ", " +
                               std::to_string(j) + ") is not finite");
    const VectorXd h = evaluate(model, block.topRows(n));
    for (int i = 0; i < n; ++i) out.H(order[r.begin() + i]) = h(i);
    advance_stage(progress, n);
  }, tbb::simple_partitioner());  // chunks of at most kAssemblyBlock edges: the block's rows
  out.seconds.emplace_back("edge_assembly", seconds_since(start));
  return out;
}

EdgeFeatures edge_features_posed(const Mesh& mesh, const MatrixXdRow& reference_criteria,
                                 const FeatureOptions& options) {
  validate_reference(mesh, reference_criteria, options);
  return compute_edge_features(mesh, options, &reference_criteria);
}

}  // namespace meshseg
